// palette.cpp — named colour ramps and colourings (host).
#include "vdbvox/procedural/palette.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <cmath>

namespace vdbvox {

Palette::Palette(std::vector<Rgba8> stops) : mStops(std::move(stops)) {}

const std::vector<std::string>& Palette::names()
{
    static const std::vector<std::string> n = {"grey", "heat", "terrain", "rainbow", "ocean"};
    return n;
}

Palette Palette::named(const std::string& name)
{
    // Hand-picked stops (ours); each ramp rises in brightness so height or
    // density reads at a glance.
    if (name == "grey" || name == "gray") return Palette({{24, 24, 24, 255}, {240, 240, 240, 255}});
    if (name == "heat")
        return Palette(
            {{20, 0, 0, 255}, {170, 20, 0, 255}, {240, 120, 0, 255}, {255, 220, 60, 255}, {255, 255, 230, 255}});
    if (name == "terrain")
        return Palette(
            {{30, 60, 150, 255}, {220, 200, 140, 255}, {70, 150, 60, 255}, {120, 90, 60, 255}, {245, 245, 250, 255}});
    if (name == "rainbow")
        return Palette(
            {{120, 40, 200, 255}, {40, 90, 230, 255}, {40, 200, 120, 255}, {240, 220, 40, 255}, {230, 50, 40, 255}});
    if (name == "ocean") return Palette({{5, 20, 60, 255}, {20, 100, 170, 255}, {120, 220, 230, 255}});
    std::string list;
    for (const auto& n : names()) list += (list.empty() ? "" : ", ") + n;
    throw UsageError("unknown palette '" + name + "' (known: " + list + ")");
}

Rgba8 Palette::at(double t) const
{
    if (mStops.empty()) return Rgba8(255, 255, 255, 255);
    if (mStops.size() == 1 || !(t > 0.0)) return mStops.front();
    if (t >= 1.0) return mStops.back();
    const double s = t * double(mStops.size() - 1);
    const size_t i = std::min(size_t(s), mStops.size() - 2);
    const double f = s - double(i);
    const Rgba8 a = mStops[i], b = mStops[i + 1];
    auto mix = [f](uint8_t x, uint8_t y) { return uint8_t(std::lround(double(x) + (double(y) - double(x)) * f)); };
    return Rgba8(mix(a.r(), b.r()), mix(a.g(), b.g()), mix(a.b(), b.b()), mix(a.a(), b.a()));
}

ColourBy Colouring::parseBy(const std::string& text)
{
    if (text == "x") return ColourBy::X;
    if (text == "y" || text == "height") return ColourBy::Y;
    if (text == "z") return ColourBy::Z;
    if (text == "radius") return ColourBy::Radius;
    if (text == "density") return ColourBy::Density;
    throw UsageError("unknown palette index '" + text + "' (known: x, y, z, height, radius, density)");
}

void Colouring::defaultRange(ColourBy by, double& lo, double& hi)
{
    switch (by) {
    case ColourBy::Radius: lo = 0.0, hi = 1.75; break;
    case ColourBy::Density: lo = 0.0, hi = 0.25; break;
    default: lo = -1.0, hi = 1.0; break;
    }
}

Rgba8 Colouring::evaluate(const DVec3& p, double signedDistance) const
{
    double v = 0.0;
    switch (by) {
    case ColourBy::Constant: return colour;
    case ColourBy::X: v = p.x; break;
    case ColourBy::Y: v = p.y; break;
    case ColourBy::Z: v = p.z; break;
    case ColourBy::Radius: v = glm::length(p); break;
    case ColourBy::Density: v = -signedDistance; break;
    }
    return palette.at(hi > lo ? (v - lo) / (hi - lo) : 0.0);
}

} // namespace vdbvox
