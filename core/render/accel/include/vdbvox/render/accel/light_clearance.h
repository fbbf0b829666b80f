// render/accel/light_clearance.h — building a point light's clearance map
// (views/light_clearance.h): the start-depth map of a camera at the light.
//
// Runs on: host, once per light per frame that traces shadow rays (first hit
// with --shadows).  The camera looks from the light at the centre of the
// volume's bounds with a square image whose cone just holds their bounding
// sphere, so every point of the volume projects into it; a light inside that
// sphere gets no map (its shadow rays walk to the light, as without one).
// Building costs about what the camera's own start-depth map costs (one
// projection per occupied cube), far less than the empty walking it saves.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/views/light_clearance.h"
#include "vdbvox/views/skip_grid.h"

#include <cstddef>

namespace vdbvox {

class LightClearanceMap {
public:
    /// Pixels across the light's square image (blocks of StartDepthMap::kLog2Block).
    static constexpr int kImageSize = 1024;

    LightClearanceMap() = default;
    /// The map of the light at `light` over the grid's occupied cubes inside
    /// the index-space box [lo, hi]; empty (disabled) when the grid is, or
    /// when the light lies inside the box's bounding sphere.  `refinement`
    /// as for StartDepthMap::build.
    static LightClearanceMap build(const SkipGridView& grid, const Vec3& lo, const Vec3& hi, const Vec3& light,
                                   const CubeRefinement* refinement = nullptr);

    bool enabled() const { return mDepths.enabled(); }
    /// The kernels' view; valid while this object lives and is not moved.
    LightClearanceView view() const;
    size_t bytes() const { return mDepths.bytes(); }

private:
    StartDepthMap mDepths;
    LightClearanceView mView; ///< all but the depth pointer
};

} // namespace vdbvox
