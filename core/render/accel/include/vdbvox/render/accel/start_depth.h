// render/accel/start_depth.h — per block of pixels, how far every primary ray is sure to
// meet nothing: the nearest cube of the skip grid that may hold a voxel,
// splatted into a coarse depth buffer.
//
// Runs on: host.  The CPU renderer builds it per frame (perspective and
// orthographic cameras) from the skip grid's occupied cubes: each cube — or
// where the view knows its voxels, the tight box of them or of each of its
// octants — grown by kClearanceVoxels and a rounding allowance, is projected
// to the image; every block of 2x2 pixels its projection's bounding
// rectangle touches keeps the smallest parameter at which a ray meets the
// grown box (the distance from the eye to its nearest voxel; orthographic:
// from the image plane), and the largest at its far side.  A ray whose
// parameter is below its block's value is outside every grown box, so it is
// clear of every voxel (by kClearanceVoxels at least); a block no box
// touches holds +infinity and its rays meet nothing.
// Primary rays then start their march there (marchStart in render_kernel.h):
// the image is unchanged, only empty space is skipped — per block instead of
// per ray, and exactly up to the first occupied cube rather than near it.
// This is a conservative depth pre-pass by rasterising coarse occupancy, as
// GPU voxel renderers do with brick bounding boxes; here it only bounds where
// rays start, and the ray cast decides every hit.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/ray_generator.h"
#include "vdbvox/views/skip_grid.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vdbvox {

/// What a view knows about the voxels inside one of the skip grid's occupied
/// cubes beyond "it may hold one" — the octree's bricks say exactly which
/// voxels are set (octree_acceleration.h).  The start-depth map then splats
/// the tight box of the cube's voxels, or of each octant's
/// (StartDepthMap::kSplitGain), at the distance of its nearest voxels
/// instead of the whole cube at the cube's.  Asked once per occupied cube
/// while the map is built.
class CubeRefinement {
public:
    enum class Answer {
        WholeCube, ///< nothing more is known: splat the whole cube
        Empty,     ///< the cube holds no voxel: splat nothing
        Voxels,    ///< the cube's voxels are the bits of `words`
    };
    virtual ~CubeRefinement() = default;
    /// For the grid's cube `index` (its linear index): the answer, and for
    /// Voxels the cube's occupancy as eight words, word z holding bit x + 8y
    /// for the cube-relative voxel (x, y, z).
    virtual Answer refine(int64_t index, uint64_t words[8]) const = 0;
};

class StartDepthMap {
public:
    /// Blocks are 2^kLog2Block pixels square: 2x2, which took 7% off the
    /// bunny's first hit against 4x4 once the footprints lost their pixel of
    /// slack (6.5% fewer steps for a map four times larger: 4 MB at 1080p).
    static constexpr int kLog2Block = 1;
    /// A refined cube is splatted as the tight box of its voxels, or as its
    /// octants' (4^3 voxels) where one of them would start its rays more
    /// than kSplitGain voxels later: on the bunny at 512^3 and 1080p, 24%
    /// fewer steps for primary rays and 11% off the first-hit frame, with
    /// four times the footprints.  Splitting on into 2^3 parts took 40% of
    /// the steps off, but its sixteen times the footprints cost more to
    /// splat than the steps saved.
    static constexpr double kSplitGain = 1.0;
    /// The map is filled in bands of this many block rows, each by its own
    /// footprints: 16 rows of a 1080p frame's blocks are 120 KB of depths
    /// and far bounds, which stay in cache while the band is splatted.
    static constexpr int kBandRows = 16;
    /// How far (voxels, L-infinity) a point before its block's depth stays
    /// from every voxel, before the rounding allowance.  A walk that starts
    /// outside every voxel meets the same voxels at the same parameters
    /// (crossings are computed from the ray, not from where its walk began),
    /// so the margin only has to outlast rounding: the start point lands in
    /// an empty voxel.  Half a voxel, as before, cost the bunny at 512^3 and
    /// 1080p 26% more primary-ray steps (1.49 -> 1.10 per pixel without it)
    /// and 11% of its first-hit frame; lights' maps lost 23% of their shadow
    /// rays' steps.  The same images (tests against frames without maps).
    static constexpr double kClearanceVoxels = 1.0 / 64.0;
    /// How much the boxes grow (voxels, each side): kClearanceVoxels and an
    /// allowance for the float rounding of the rays' points, relative to the
    /// coordinates' magnitude — the eye's too, as far as it may be.
    static double growthVoxels(const Vec3& eye, const Vec3& lo, const Vec3& hi);
    /// No camera map is built where the boxes would grow by more than this
    /// (build's maxGrowth): an eye some 10^6 voxels off (a telephoto view
    /// from afar) rounds its rays' points by voxels, and each box's footprint
    /// becomes the rounding's rather than the box's; the splats then cost
    /// more than the steps they save.  Measured on the bunny at 512^3, 1080p,
    /// 2 threads: an eye 1.6e6 voxels off (growth 16) still gained (242 ms
    /// with its map, 355 ms without); one 3.6e7 off (growth 360) would take
    /// about a second to splat.  Light maps stop sooner (light_clearance.h).
    /// Without a map the rays start where the skip grid lets them.
    static constexpr double kMaxGrowthVoxels = 32.0;

    /// Which rays of a pixel the map answers for.  Centres: the one ray
    /// through the pixel's centre, as a camera frame traces (supersampled
    /// frames too: their samples are the centres of a larger frame,
    /// render/supersample.h).  Areas: every point that rounds to the pixel,
    /// as a lookup by a projected point does (the light clearance maps,
    /// views/light_clearance.h).  A cube's footprint then covers the pixels
    /// whose centre (or half-pixel square) its projection reaches, an eighth
    /// of a pixel more for the rounding of the rays' float directions
    /// against the footprint's doubles — with a whole pixel of slack each
    /// side, as before, a footprint reached into the next block of 4 pixels
    /// about half the time and gave it a nearer start: 9% more steps on the
    /// bunny's primary rays.
    enum class Coverage : uint8_t { Centres, Areas };
    /// How finely a refined cube is splatted.  Octants: its voxels' tight
    /// box, or its octants' (kSplitGain) — what a camera frame pays for
    /// once.  Parts: the tight boxes of its voxels' 2^3 parts, up to 64 per
    /// cube — for a map that is built once and read by many frames (a still
    /// light's, light_clearance.h), where the closer bound pays back.
    enum class Detail : uint8_t { Octants, Parts };

    StartDepthMap() = default;
    /// The map for a camera's rays (perspective or orthographic) over an
    /// image of width x height, from the grid's cubes of distance 0; empty
    /// (disabled) for a disabled grid, or an eye so far off that the
    /// boxes would grow by more than `maxGrowth` voxels (growthVoxels).
    /// `lo`/`hi`: the active bounds
    /// as index-space corners (every voxel lies inside).
    /// `refinement`: what the view knows inside each occupied cube (null:
    /// every occupied cube is splatted whole).  Maps of Coverage::Areas
    /// keep no far bounds (their readers, the light clearance maps, ask for
    /// start depths only).
    static StartDepthMap build(const SkipGridView& grid, const Vec3& lo, const Vec3& hi, const RayGenerator& rays,
                               int width, int height, const CubeRefinement* refinement = nullptr,
                               Coverage coverage = Coverage::Centres, Detail detail = Detail::Octants,
                               double maxGrowth = kMaxGrowthVoxels);

    bool enabled() const { return !mDepth.empty(); }
    /// The parameter before which the ray of pixel (x, y) meets nothing.
    float at(int x, int y) const
    {
        return mDepth[size_t(y >> kLog2Block) * size_t(mBlocksX) + size_t(x >> kLog2Block)];
    }
    /// The parameter after which the ray of pixel (x, y) meets nothing: the
    /// farthest point of any grown cube whose footprint touches its block
    /// (Coverage::Centres maps only).
    float farAt(int x, int y) const
    {
        return mFar[size_t(y >> kLog2Block) * size_t(mBlocksX) + size_t(x >> kLog2Block)];
    }
    /// Whether no ray of the pixels [x0, x1) x [y0, y1) can meet a voxel.
    bool allEmpty(int x0, int y0, int x1, int y1) const;
    size_t bytes() const { return (mDepth.size() + mFar.size()) * sizeof(float); }
    /// The blocks' start depths, row by row (blocksX() per row); null when disabled.
    const float* depths() const { return mDepth.empty() ? nullptr : mDepth.data(); }
    int blocksX() const { return mBlocksX; }
    int blocksY() const { return mBlocksY; }

private:
    std::vector<float> mDepth;
    std::vector<float> mFar;
    int mBlocksX = 0;
    int mBlocksY = 0;
};

} // namespace vdbvox
