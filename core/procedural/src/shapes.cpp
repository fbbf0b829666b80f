// shapes.cpp — the shape catalogue: signed distances and their parameters (host).
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace vdbvox {

namespace {

const std::vector<double>& param(const ShapeParams& p, const std::string& name)
{
    return p.at(name); // makeShape() fills every declared parameter
}
DVec3 vec(const ShapeParams& p, const std::string& name)
{
    const auto& v = param(p, name);
    return DVec3(v[0], v[1], v[2]);
}
double scalar(const ShapeParams& p, const std::string& name)
{
    return param(p, name)[0];
}

class Sphere final : public Shape {
public:
    Sphere(const DVec3& c, double r) : mCentre(c), mRadius(r) {}
    std::string name() const override { return "sphere"; }
    bool boundsDistance() const override { return true; }
    double signedDistance(const DVec3& p) const override { return glm::length(p - mCentre) - mRadius; }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        lo = mCentre - DVec3(mRadius);
        hi = mCentre + DVec3(mRadius);
    }

private:
    DVec3 mCentre;
    double mRadius;
};

class Box final : public Shape {
public:
    Box(const DVec3& c, const DVec3& half) : mCentre(c), mHalf(half) {}
    std::string name() const override { return "box"; }
    bool boundsDistance() const override { return true; }
    double signedDistance(const DVec3& p) const override
    {
        const DVec3 q = glm::abs(p - mCentre) - mHalf;
        const double outside = glm::length(glm::max(q, DVec3(0.0)));
        const double inside = std::min(std::max({q.x, q.y, q.z}), 0.0);
        return outside + inside;
    }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        lo = mCentre - mHalf;
        hi = mCentre + mHalf;
    }

private:
    DVec3 mCentre, mHalf;
};

/// A torus around the world Y axis through its centre (ring in the XZ plane).
class Torus final : public Shape {
public:
    Torus(const DVec3& c, double major, double minor) : mCentre(c), mMajor(major), mMinor(minor) {}
    std::string name() const override { return "torus"; }
    bool boundsDistance() const override { return true; }
    double signedDistance(const DVec3& p) const override
    {
        const DVec3 d = p - mCentre;
        const double ring = std::sqrt(d.x * d.x + d.z * d.z) - mMajor;
        return std::sqrt(ring * ring + d.y * d.y) - mMinor;
    }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        const double r = mMajor + mMinor;
        lo = mCentre - DVec3(r, mMinor, r);
        hi = mCentre + DVec3(r, mMinor, r);
    }

private:
    DVec3 mCentre;
    double mMajor, mMinor;
};

/// A cylinder along the world Y axis.
class Cylinder final : public Shape {
public:
    Cylinder(const DVec3& c, double r, double halfHeight) : mCentre(c), mRadius(r), mHalf(halfHeight) {}
    std::string name() const override { return "cylinder"; }
    bool boundsDistance() const override { return true; }
    double signedDistance(const DVec3& p) const override
    {
        const DVec3 d = p - mCentre;
        const double radial = std::sqrt(d.x * d.x + d.z * d.z) - mRadius, axial = std::abs(d.y) - mHalf;
        return std::min(std::max(radial, axial), 0.0) + glm::length(glm::max(DVec3(radial, axial, 0.0), DVec3(0.0)));
    }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        lo = mCentre - DVec3(mRadius, mHalf, mRadius);
        hi = mCentre + DVec3(mRadius, mHalf, mRadius);
    }

private:
    DVec3 mCentre;
    double mRadius, mHalf;
};

/// Shapes filling a box domain by an implicit test (not a true distance:
/// only the sign is used, which is all voxelization needs).
class DomainShape : public Shape {
public:
    DomainShape(const DVec3& lo, const DVec3& hi) : mLo(lo), mHi(hi) {}
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        lo = mLo;
        hi = mHi;
    }
    double signedDistance(const DVec3& p) const override
    {
        if (p.x < mLo.x || p.y < mLo.y || p.z < mLo.z || p.x > mHi.x || p.y > mHi.y || p.z > mHi.z) return 1.0;
        return implicitValue(p);
    }

protected:
    /// <= 0 inside; its magnitude grows away from the surface (what a
    /// density palette shows), though it is not a true distance.
    virtual double implicitValue(const DVec3& p) const = 0;
    DVec3 mLo, mHi;
};

/// A gyroid sheet: |sin x cos y + sin y cos z + sin z cos x| <= thickness.
class Gyroid final : public DomainShape {
public:
    Gyroid(double cells, double thickness) : DomainShape(DVec3(-1.0), DVec3(1.0)), mK(cells * kPi), mT(thickness) {}
    std::string name() const override { return "gyroid"; }

protected:
    double implicitValue(const DVec3& q) const override
    {
        const DVec3 p = q * mK;
        return std::abs(std::sin(p.x) * std::cos(p.y) + std::sin(p.y) * std::cos(p.z) + std::sin(p.z) * std::cos(p.x)) -
               mT;
    }

private:
    double mK, mT;
};

/// Ground below the height field y = amplitude * sin(f x) * sin(f z) + offset.
class SineHeight final : public DomainShape {
public:
    SineHeight(double amplitude, double frequency, double offset)
        : DomainShape(DVec3(-1.0), DVec3(1.0)), mA(amplitude), mF(frequency * kPi), mO(offset)
    {}
    std::string name() const override { return "heightfield"; }

protected:
    double implicitValue(const DVec3& p) const override
    {
        return p.y - (mA * std::sin(mF * p.x) * std::sin(mF * p.z) + mO);
    }

private:
    double mA, mF, mO;
};

/// Our own gradient noise: a hashed unit gradient per lattice corner,
/// quintic-faded trilinear blend; fractal Brownian motion sums octaves.
double hashUnit(int64_t x, int64_t y, int64_t z, uint64_t seed, int channel)
{
    uint64_t h = seed * 0x9e3779b97f4a7c15ull ^ uint64_t(x) * 0xbf58476d1ce4e5b9ull ^
                 uint64_t(y) * 0x94d049bb133111ebull ^ uint64_t(z) * 0xd6e8feb86659fd93ull ^
                 uint64_t(channel) * 0x2545f4914f6cdd1dull;
    h ^= h >> 31;
    h *= 0x7fb5d329728ea185ull;
    h ^= h >> 27;
    return double(h >> 11) * (1.0 / 9007199254740992.0); // [0, 1)
}

double gradientNoise(const DVec3& p, uint64_t seed)
{
    const DVec3 f = glm::floor(p);
    const DVec3 t = p - f;
    auto fade = [](double v) { return v * v * v * (v * (v * 6.0 - 15.0) + 10.0); };
    const DVec3 u(fade(t.x), fade(t.y), fade(t.z));
    double result = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        const int dx = corner & 1, dy = (corner >> 1) & 1, dz = (corner >> 2) & 1;
        const int64_t cx = int64_t(f.x) + dx, cy = int64_t(f.y) + dy, cz = int64_t(f.z) + dz;
        DVec3 g(hashUnit(cx, cy, cz, seed, 0) * 2.0 - 1.0, hashUnit(cx, cy, cz, seed, 1) * 2.0 - 1.0,
                hashUnit(cx, cy, cz, seed, 2) * 2.0 - 1.0);
        const double len = glm::length(g);
        g = len > 1e-9 ? g / len : DVec3(1, 0, 0);
        const double w = (dx ? u.x : 1.0 - u.x) * (dy ? u.y : 1.0 - u.y) * (dz ? u.z : 1.0 - u.z);
        result += w * glm::dot(g, t - DVec3(dx, dy, dz));
    }
    return result; // about [-0.9, 0.9]
}

class FractalNoise final : public DomainShape {
public:
    FractalNoise(double frequency, int octaves, double threshold, uint64_t seed)
        : DomainShape(DVec3(-1.0), DVec3(1.0)), mF(frequency), mOctaves(octaves), mThreshold(threshold), mSeed(seed)
    {}
    std::string name() const override { return "noise"; }

protected:
    double implicitValue(const DVec3& p) const override
    {
        double sum = 0.0, amp = 0.5, freq = mF;
        for (int o = 0; o < mOctaves; ++o, amp *= 0.5, freq *= 2.0)
            sum += amp * gradientNoise(p * freq, mSeed + uint64_t(o));
        return mThreshold - sum; // dense where the noise is high
    }

private:
    double mF;
    int mOctaves;
    double mThreshold;
    uint64_t mSeed;
};

/// Each voxel centre independently inside with probability `fill` (the
/// thesis's random distribution), from a hash of its position and the seed.
class Scatter final : public DomainShape {
public:
    Scatter(double fill, uint64_t seed) : DomainShape(DVec3(-1.0), DVec3(1.0)), mFill(fill), mSeed(seed) {}
    std::string name() const override { return "scatter"; }

protected:
    double implicitValue(const DVec3& p) const override
    {
        const int64_t qx = std::llround(p.x * 1048576.0), qy = std::llround(p.y * 1048576.0),
                      qz = std::llround(p.z * 1048576.0);
        const double u = hashUnit(qx, qy, qz, mSeed, 7);
        return u < mFill ? u - mFill : std::max(u - mFill, 1e-12); // inside exactly when u < fill
    }

private:
    double mFill;
    uint64_t mSeed;
};

/// The Menger sponge of `iterations` levels filling the cube centre +- half.
class Menger final : public Shape {
public:
    Menger(const DVec3& c, double half, int iterations) : mCentre(c), mHalf(half), mIterations(iterations) {}
    std::string name() const override { return "menger"; }
    double signedDistance(const DVec3& p) const override
    {
        DVec3 q = (p - mCentre) / (2.0 * mHalf) + DVec3(0.5); // [0,1)^3 inside the cube
        if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= 1 || q.y >= 1 || q.z >= 1) return 1.0;
        for (int i = 0; i < mIterations; ++i) {
            q *= 3.0;
            const int cx = int(q.x), cy = int(q.y), cz = int(q.z);
            // A point is removed when at least two of its digits are the middle one.
            if ((cx == 1) + (cy == 1) + (cz == 1) >= 2) return 1.0;
            q -= DVec3(cx, cy, cz);
        }
        return -1.0;
    }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        lo = mCentre - DVec3(mHalf);
        hi = mCentre + DVec3(mHalf);
    }

private:
    DVec3 mCentre;
    double mHalf;
    int mIterations;
};

std::string listNames(const std::vector<std::string>& names)
{
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
    return s;
}

} // namespace

const std::vector<ShapeInfo>& shapeCatalogue()
{
    static const std::vector<ShapeInfo> catalogue = {
        {"sphere", "a ball", {{"center", {0, 0, 0}, "centre (world units)"}, {"radius", {0.8}, "radius"}}},
        {"box",
         "an axis-aligned box",
         {{"center", {0, 0, 0}, "centre"}, {"half_size", {0.6, 0.6, 0.6}, "half extents per axis"}}},
        {"torus",
         "a ring around the Y axis",
         {{"center", {0, 0, 0}, "centre"},
          {"major", {0.6}, "distance from the centre to the tube's centre line"},
          {"minor", {0.25}, "tube radius"}}},
        {"cylinder",
         "a cylinder along the Y axis",
         {{"center", {0, 0, 0}, "centre"}, {"radius", {0.5}, "radius"}, {"half_height", {0.7}, "half its length"}}},
        {"gyroid",
         "a gyroid sheet filling [-1,1]^3",
         {{"cells", {2}, "periods across the domain"},
          {"thickness", {0.3}, "sheet half-thickness in the implicit value"}}},
        {"heightfield",
         "ground under a sine-wave height field over [-1,1]^3",
         {{"amplitude", {0.3}, "wave height"},
          {"frequency", {2}, "waves across the domain"},
          {"offset", {-0.2}, "mean ground height"}}},
        {"noise",
         "fractal gradient noise (fBm) above a threshold, over [-1,1]^3",
         {{"frequency", {3}, "base frequency"},
          {"octaves", {4}, "octaves summed"},
          {"threshold", {0.05}, "density cut"},
          {"seed", {1}, "random seed"}}},
        {"scatter",
         "random voxels: each centre inside with probability fill, over [-1,1]^3",
         {{"fill", {0.05}, "fill fraction 0..1"}, {"seed", {1}, "random seed"}}},
        {"menger",
         "a Menger sponge",
         {{"center", {0, 0, 0}, "centre"},
          {"half_size", {0.9}, "half its edge"},
          {"iterations", {3}, "levels of holes"}}},
    };
    return catalogue;
}

ShapeParams parseShapeParams(const std::string& text)
{
    ShapeParams out;
    std::stringstream list(text);
    std::string item;
    while (std::getline(list, item, ',')) {
        if (item.empty()) continue;
        const auto eq = item.find('=');
        if (eq == std::string::npos || eq == 0)
            throw UsageError("shape parameter '" + item + "' is not of the form name=value");
        const std::string key = item.substr(0, eq);
        std::stringstream values(item.substr(eq + 1));
        std::string v;
        std::vector<double> nums;
        while (std::getline(values, v, ';')) {
            size_t used = 0;
            double d = 0.0;
            try {
                d = std::stod(v, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != v.size() || !std::isfinite(d))
                throw UsageError("shape parameter '" + key + "': '" + v + "' is not a number");
            nums.push_back(d);
        }
        if (nums.empty()) throw UsageError("shape parameter '" + key + "' has no value");
        out[key] = nums;
    }
    return out;
}

std::unique_ptr<Shape> makeShape(const std::string& name, const ShapeParams& given)
{
    const ShapeInfo* info = nullptr;
    std::vector<std::string> names;
    for (const auto& s : shapeCatalogue()) {
        names.push_back(s.name);
        if (s.name == name) info = &s;
    }
    if (!info) throw UsageError("unknown shape '" + name + "' (known: " + listNames(names) + ")");

    ShapeParams p;
    std::vector<std::string> valid;
    for (const auto& param : info->parameters) {
        valid.push_back(param.name);
        p[param.name] = param.defaults;
    }
    for (const auto& [key, values] : given) {
        auto it = p.find(key);
        if (it == p.end())
            throw UsageError("shape '" + name + "' has no parameter '" + key + "' (valid: " + listNames(valid) + ")");
        if (values.size() != it->second.size())
            throw UsageError(detail::concat("shape parameter '", key, "' takes ", it->second.size(),
                                            it->second.size() == 1 ? " value" : " values separated by ';'", ", got ",
                                            values.size()));
        it->second = values;
    }
    auto positive = [&](const char* key) {
        for (double v : p[key])
            if (!(v > 0.0)) throw UsageError(detail::concat("shape parameter '", key, "' must be positive, got ", v));
    };
    if (name == "sphere") {
        positive("radius");
        return std::make_unique<Sphere>(vec(p, "center"), scalar(p, "radius"));
    }
    if (name == "box") {
        positive("half_size");
        return std::make_unique<Box>(vec(p, "center"), vec(p, "half_size"));
    }
    auto range = [&](const char* key, double lo, double hi) {
        const double v = scalar(p, key);
        if (!(v >= lo && v <= hi))
            throw UsageError(detail::concat("shape parameter '", key, "' must be in ", lo, "..", hi, ", got ", v));
        return v;
    };
    if (name == "torus") {
        positive("major");
        positive("minor");
        return std::make_unique<Torus>(vec(p, "center"), scalar(p, "major"), scalar(p, "minor"));
    }
    if (name == "cylinder") {
        positive("radius");
        positive("half_height");
        return std::make_unique<Cylinder>(vec(p, "center"), scalar(p, "radius"), scalar(p, "half_height"));
    }
    if (name == "gyroid") return std::make_unique<Gyroid>(range("cells", 0.01, 1000), range("thickness", 0, 3));
    if (name == "heightfield")
        return std::make_unique<SineHeight>(range("amplitude", 0, 10), range("frequency", 0, 1000),
                                            range("offset", -10, 10));
    if (name == "noise")
        return std::make_unique<FractalNoise>(range("frequency", 0.001, 1e4), int(range("octaves", 1, 16)),
                                              range("threshold", -2, 2), uint64_t(range("seed", 0, 4294967295.0)));
    if (name == "scatter")
        return std::make_unique<Scatter>(range("fill", 0, 1), uint64_t(range("seed", 0, 4294967295.0)));
    positive("half_size");
    return std::make_unique<Menger>(vec(p, "center"), scalar(p, "half_size"), int(range("iterations", 0, 8)));
}

} // namespace vdbvox
