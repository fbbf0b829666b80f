// procedural/palette.h — colour ramps, and how a scene layer's voxels are coloured.
//
// Runs on: host.  Immutable values, safe to share between threads.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/voxel.h"

#include <string>
#include <vector>

namespace vdbvox {

/// A colour ramp: evenly spaced stops, linearly interpolated in 8-bit sRGB.
class Palette {
public:
    Palette() = default;
    explicit Palette(std::vector<Rgba8> stops);
    /// Named ramps: grey, heat, terrain, rainbow, ocean.  Unknown names throw
    /// UsageError listing the valid ones.
    static Palette named(const std::string& name);
    static const std::vector<std::string>& names();
    /// t in [0,1] (clamped).
    Rgba8 at(double t) const;
    bool empty() const { return mStops.empty(); }

private:
    std::vector<Rgba8> mStops;
};

/// What a palette is indexed by.
enum class ColourBy { Constant, X, Y, Z, Radius, Density };

/// How a layer's voxels are coloured.  `lo`/`hi` map the indexing quantity
/// to the palette's [0,1]: world coordinates for x/y/z (default -1..1), the
/// distance from the world origin for radius (0..1.75), and for density the
/// depth inside the shape in world units (0..0.25).
struct Colouring {
    ColourBy by = ColourBy::Constant;
    Rgba8 colour{230, 140, 60, 255};
    Palette palette;
    double lo = -1.0;
    double hi = 1.0;

    Rgba8 evaluate(const DVec3& p, double signedDistance) const;
    /// Parses "x|y|z|height|radius|density" (height = y) and sets the default range.
    static ColourBy parseBy(const std::string& text);
    static void defaultRange(ColourBy by, double& lo, double& hi);
};

} // namespace vdbvox
