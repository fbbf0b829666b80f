// procedural.cpp — procedural shapes and their parallel voxelization (host).
#include "vdbvox/procedural.h"
#include "vdbvox/error.h"
#include "vdbvox/system.h"
#include "vdbvox/transform.h"
#include "vdbvox/volume.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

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
double scalar(const ShapeParams& p, const std::string& name) { return param(p, name)[0]; }

class Sphere final : public Shape {
public:
    Sphere(const DVec3& c, double r) : mCentre(c), mRadius(r) {}
    std::string name() const override { return "sphere"; }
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

class Union final : public Shape {
public:
    explicit Union(std::vector<std::unique_ptr<Shape>> parts) : mParts(std::move(parts)) {}
    std::string name() const override { return "union"; }
    double signedDistance(const DVec3& p) const override
    {
        double d = std::numeric_limits<double>::infinity();
        for (const auto& s : mParts) d = std::min(d, s->signedDistance(p));
        return d;
    }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        lo = DVec3(std::numeric_limits<double>::infinity());
        hi = -lo;
        for (const auto& s : mParts) {
            DVec3 l, h;
            s->worldBounds(l, h);
            lo = glm::min(lo, l);
            hi = glm::max(hi, h);
        }
    }

private:
    std::vector<std::unique_ptr<Shape>> mParts;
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
        {"box", "an axis-aligned box",
         {{"center", {0, 0, 0}, "centre"}, {"half_size", {0.6, 0.6, 0.6}, "half extents per axis"}}},
        {"torus", "a ring around the Y axis",
         {{"center", {0, 0, 0}, "centre"},
          {"major", {0.6}, "distance from the centre to the tube's centre line"},
          {"minor", {0.25}, "tube radius"}}},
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
                                            it->second.size() == 1 ? " value" : " values separated by ';'",
                                            ", got ", values.size()));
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
    positive("major");
    positive("minor");
    return std::make_unique<Torus>(vec(p, "center"), scalar(p, "major"), scalar(p, "minor"));
}

std::unique_ptr<Shape> makeUnion(std::vector<std::unique_ptr<Shape>> parts)
{
    VDBVOX_CHECK(!parts.empty(), "a union needs at least one shape");
    if (parts.size() == 1) return std::move(parts.front());
    return std::make_unique<Union>(std::move(parts));
}

namespace {

/// The index box of `extent` that can contain voxels of `shape`.
CoordBBox candidateBox(const Shape& shape, const Transform& xform, const CoordBBox& extent)
{
    DVec3 lo, hi;
    shape.worldBounds(lo, hi);
    const DVec3 ilo = xform.worldToIndex(lo), ihi = xform.worldToIndex(hi);
    CoordBBox box;
    for (int a = 0; a < 3; ++a) {
        // A voxel is inside when its centre (i + 0.5) is; widen by one for rounding.
        const double l = std::floor(ilo[a] - 0.5) - 1.0, h = std::ceil(ihi[a] - 0.5) + 1.0;
        const double cl = std::max(l, double(extent.min[a])), ch = std::min(h, double(extent.max[a]));
        if (cl > ch) return CoordBBox();
        (a == 0 ? box.min.x : a == 1 ? box.min.y : box.min.z) = int32_t(cl);
        (a == 0 ? box.max.x : a == 1 ? box.max.y : box.max.z) = int32_t(ch);
    }
    return box;
}

} // namespace

uint64_t estimateShapeVoxels(const Shape& shape, const Transform& xform, int res)
{
    return uint64_t(candidateBox(shape, xform, CoordBBox::fromDim(res, res, res)).volume());
}

GenerateStats generateInto(Volume& volume, const Shape& shape, Rgba8 colour, int threads)
{
    const auto start = std::chrono::steady_clock::now();
    GenerateStats stats;
    const CoordBBox box = candidateBox(shape, volume.transform(), volume.extent());
    if (box.empty()) return stats;
    colour = colour.normalized(); // alpha 0 carves: the shape's voxels are erased
    const Transform xform = volume.transform();

    // Slabs of constant x, evaluated in parallel a chunk at a time and
    // inserted in x order: the batches arrive sorted, the result does not depend
    // on scheduling, and the staging memory stays bounded by one chunk.
    const int workers = threads > 0 ? threads : hardwareThreads();
    const int32_t chunk = std::max<int32_t>(8, 4 * workers);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    std::vector<std::vector<VoxelRecord>> slabs(static_cast<size_t>(chunk));
    for (int32_t x0 = box.min.x; x0 <= box.max.x; x0 += chunk) {
        const int32_t x1 = std::min<int64_t>(int64_t(x0) + chunk - 1, box.max.x);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int32_t>(x0, x1 + 1), [&](const tbb::blocked_range<int32_t>& r) {
                for (int32_t x = r.begin(); x != r.end(); ++x) {
                    auto& slab = slabs[size_t(x - x0)];
                    slab.clear();
                    for (int32_t y = box.min.y; y <= box.max.y; ++y)
                        for (int32_t z = box.min.z; z <= box.max.z; ++z) {
                            const Coord c(x, y, z);
                            if (shape.signedDistance(xform.voxelCenter(c)) <= 0.0) slab.push_back({c, colour});
                        }
                }
            });
        });
        for (int32_t x = x0; x <= x1; ++x) {
            const auto& slab = slabs[size_t(x - x0)];
            volume.insertBatch(slab.data(), slab.size());
            stats.voxelsSet += slab.size();
        }
    }
    stats.voxelsEvaluated = uint64_t(box.volume());
    stats.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

} // namespace vdbvox
