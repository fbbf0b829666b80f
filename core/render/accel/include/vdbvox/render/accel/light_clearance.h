// render/accel/light_clearance.h — building a point light's clearance map
// (views/light_clearance.h): the start-depth map of a camera at the light.
//
// Runs on: host, for each light of a frame that traces shadow rays (first
// hit with --shadows) whose map the AccelerationCache does not hold yet.
// The camera looks from the light at the centre of the volume's bounds with
// a square image whose cone just holds their bounding sphere, so every point
// of the volume projects into it; a light inside that sphere gets no map
// (its shadow rays walk to the light, as without one).  A coarse map costs
// about what the camera's own start-depth map costs (one projection per
// occupied cube or octant), far less than the empty walking it saves; the
// fine one (Detail) is built for a light that stays.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/views/light_clearance.h"
#include "vdbvox/views/skip_grid.h"

#include <cstddef>
#include <cstdint>
#include <memory>

namespace vdbvox {

class LightClearanceMap {
public:
    /// How close the map's bound comes to the voxels, for what it costs.
    /// Coarse: a 1024^2 image of the cubes' (or octants') boxes — about what
    /// the camera's map costs (6 ms for the bunny at 512^3 on 2 threads), for
    /// a light that may move with the next frame.  Fine: a 2048^2 image of
    /// the voxels' 2^3 parts, about 3.5x the build, for a light that stays:
    /// its shadow rays stop within a few voxels of the surface they leave
    /// (the bunny's lit shadow rays: 6.9 -> 4.1 steps on average).
    /// FrameAcceleration::lightClearance builds the fine map when a light
    /// comes back (docs/ARCHITECTURE.md, "Light clearance").
    enum class Detail : uint8_t { Coarse, Fine };
    /// Pixels across the light's square image (blocks of StartDepthMap::kLog2Block).
    static constexpr int imageSize(Detail d) { return d == Detail::Fine ? 2048 : 1024; }
    /// No map for a light so far off that its boxes would grow by more than
    /// this (StartDepthMap::growthVoxels): a sun-like light rounds its rays'
    /// points by voxels, so each box's footprint is the rounding's, and the
    /// shadow rays stop that much short anyway.  Measured on the bunny at
    /// 512^3, 1080p, 2 threads, with shadows: growth 5 (a light 5e5 voxels
    /// off) 82 ms with the map against ~98 ms without; growth 16 about even;
    /// 32 143 ms against ~90; growth 360 (3.6e7 voxels off) took 936 ms to
    /// splat, a 1010 ms frame, 93 ms without.  Its shadow rays then walk to
    /// the bounds, as a light inside the bounds' sphere does.
    static constexpr double kMaxGrowthVoxels = 8.0;

    LightClearanceMap() = default;
    /// The map of the light at `light` over the grid's occupied cubes inside
    /// the index-space box [lo, hi]; empty (disabled) when the grid is, or
    /// when the light lies inside the box's bounding sphere or beyond where
    /// its boxes would grow by kMaxGrowthVoxels.  `refinement`
    /// as for StartDepthMap::build.
    static LightClearanceMap build(const SkipGridView& grid, const Vec3& lo, const Vec3& hi, const Vec3& light,
                                   const CubeRefinement* refinement = nullptr, Detail detail = Detail::Coarse);

    bool enabled() const { return mTiles != nullptr; }
    /// The kernels' view; valid while this object lives and is not moved.
    LightClearanceView view() const;
    size_t bytes() const { return mTileFloats * sizeof(float); }
    Detail detail() const { return mDetail; }

private:
    /// Frees an aligned array of floats.
    struct AlignedDelete {
        void operator()(float* p) const;
    };
    /// The start-depth map's blocks in LightClearanceView's tiles, on cache lines.
    std::unique_ptr<float[], AlignedDelete> mTiles;
    size_t mTileFloats = 0;
    LightClearanceView mView; ///< all but the depth pointer
    Detail mDetail = Detail::Coarse;
};

} // namespace vdbvox
