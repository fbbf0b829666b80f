// start_depth.cpp — splatting the skip grid's occupied cubes into the coarse
// start-depth buffer (host).
#include "vdbvox/render/accel/start_depth.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace vdbvox {

namespace {

/// A grown cube's footprint: the blocks its projection may touch and the
/// nearest distance from the eye to it.
struct Footprint {
    int32_t bx0, by0, bx1, by1; ///< inclusive block range
    float depth;
    float far; ///< farthest distance from the eye to the grown box
};

/// Points to continuous pixel coordinates (base/ray_generator.h): a
/// footprint is eight projections per occupied cube per frame.
using Projector = PixelProjection<double>;

} // namespace

StartDepthMap StartDepthMap::build(const SkipGridView& grid, const Vec3& lo, const Vec3& hi, const RayGenerator& rays,
                                   int width, int height, const CubeRefinement* refinement, Coverage coverage)
{
    StartDepthMap map;
    if (!grid.enabled() || rays.orthographic || width <= 0 || height <= 0) return map;
    const Projector proj = Projector::of(rays);
    if (!proj.valid) return map;
    const int block = 1 << kLog2Block;
    map.mBlocksX = (width + block - 1) / block;
    map.mBlocksY = (height + block - 1) / block;
    const float inf = std::numeric_limits<float>::infinity();
    map.mDepth.assign(size_t(map.mBlocksX) * size_t(map.mBlocksY), inf);
    map.mFar.assign(map.mDepth.size(), -inf);

    // Half a voxel of clearance, plus allowances for the float rounding of
    // the rays' own points (relative to the coordinates' magnitude).
    const DVec3 eye(rays.origin);
    const double scale = std::max({glm::length(eye), glm::length(DVec3(lo)), glm::length(DVec3(hi)), 1.0});
    const double grow = 0.5 + 1.0 / 64.0 + 1e-5 * scale;
    const int32_t cell = int32_t(1) << grid.log2Cell;
    // Pixel p's centre projects to p; its area to [p - 1/2, p + 1/2).
    // (Coverage says why the eighth.)
    const double reach = (coverage == Coverage::Areas ? 0.5 : 0.0) + 0.125;

    // 1. Footprints of the occupied cubes, in parallel over slices.
    std::vector<std::vector<Footprint>> perSlice(size_t(grid.dims[2]));
    std::atomic<bool> eyeInside{false};
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, grid.dims[2]), [&](const tbb::blocked_range<int32_t>& r) {
        for (int32_t z = r.begin(); z != r.end(); ++z) {
            std::vector<Footprint>& out = perSlice[size_t(z)];
            for (int32_t y = 0; y < grid.dims[1]; ++y) {
                const uint8_t* row = grid.distance + (int64_t(z) * grid.dims[1] + y) * grid.dims[0];
                for (int32_t x = 0; x < grid.dims[0]; ++x) {
                    if (row[x] != 0) continue;
                    const int32_t idx[3] = {x, y, z};
                    DVec3 bl, bh, corner;
                    for (int a = 0; a < 3; ++a) {
                        corner[a] = double(grid.origin[a]) + double(idx[a]) * cell;
                        bl[a] = corner[a] - grow;
                        bh[a] = corner[a] + cell + grow;
                    }
                    double dist = glm::length(glm::clamp(eye, bl, bh) - eye);
                    if (refinement) {
                        // The view may know where in the cube its voxels are.
                        const int64_t i = (int64_t(z) * grid.dims[1] + y) * grid.dims[0] + x;
                        int32_t vlo[3], vhi[3];
                        double nearest = 0.0;
                        const CubeRefinement::Answer answer =
                            refinement->refine(i, corner, eye, grow, vlo, vhi, nearest);
                        if (answer == CubeRefinement::Answer::Empty) continue;
                        if (answer == CubeRefinement::Answer::Box) {
                            for (int a = 0; a < 3; ++a) {
                                bl[a] = corner[a] + vlo[a] - grow;
                                bh[a] = corner[a] + vhi[a] + 1 + grow;
                            }
                            dist = nearest;
                        }
                    }
                    Footprint f{0, 0, map.mBlocksX - 1, map.mBlocksY - 1, 0.0f, inf};
                    if (dist <= grow) {
                        eyeInside = true;
                        out.push_back(f);
                        continue;
                    }
                    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
                    bool behind = false;
                    for (int c = 0; c < 8 && !behind; ++c) {
                        const DVec3 p((c & 1) ? bh.x : bl.x, (c & 2) ? bh.y : bl.y, (c & 4) ? bh.z : bl.z);
                        double px, py;
                        if (!proj.project(p, px, py)) {
                            behind = true;
                            break;
                        }
                        x0 = std::min(x0, px);
                        x1 = std::max(x1, px);
                        y0 = std::min(y0, py);
                        y1 = std::max(y1, py);
                    }
                    // Shrink the depth a little for the rounding of t itself.
                    f.depth = float(dist * (1.0 - 1e-6) - 1e-3);
                    const DVec3 farthest = glm::max(glm::abs(bl - eye), glm::abs(bh - eye));
                    f.far = float(glm::length(farthest) * (1.0 + 1e-6) + 1e-3);
                    // A footprint that did not project cleanly covers everything.
                    if (!(std::isfinite(x0) && std::isfinite(x1) && std::isfinite(y0) && std::isfinite(y1)))
                        behind = true;
                    if (!behind) {
                        // The pixels whose centre (area) the rectangle reaches.
                        const double bx0 = std::ceil(x0 - reach), bx1 = std::floor(x1 + reach);
                        const double by0 = std::ceil(y0 - reach), by1 = std::floor(y1 + reach);
                        if (bx1 < 0.0 || by1 < 0.0 || bx0 >= width || by0 >= height) continue;
                        f.bx0 = int32_t(std::max(0.0, bx0)) >> kLog2Block;
                        f.by0 = int32_t(std::max(0.0, by0)) >> kLog2Block;
                        f.bx1 = int32_t(std::min(double(width - 1), bx1)) >> kLog2Block;
                        f.by1 = int32_t(std::min(double(height - 1), by1)) >> kLog2Block;
                    }
                    out.push_back(f);
                }
            }
        }
    });
    if (eyeInside) {
        std::fill(map.mDepth.begin(), map.mDepth.end(), 0.0f);
        std::fill(map.mFar.begin(), map.mFar.end(), inf);
        return map;
    }

    // 2. The minimum per block, in parallel over bands of block rows (each
    //    band reads every footprint, writes only its own rows).
    const int bands = std::max(1, std::min(map.mBlocksY, 4 * tbb::this_task_arena::max_concurrency()));
    tbb::parallel_for(tbb::blocked_range<int>(0, bands), [&](const tbb::blocked_range<int>& r) {
        for (int band = r.begin(); band != r.end(); ++band) {
            const int row0 = int(int64_t(band) * map.mBlocksY / bands);
            const int row1 = int(int64_t(band + 1) * map.mBlocksY / bands) - 1;
            for (const std::vector<Footprint>& slice : perSlice)
                for (const Footprint& f : slice) {
                    const int y0 = std::max(f.by0, row0), y1 = std::min(f.by1, row1);
                    for (int y = y0; y <= y1; ++y) {
                        float* row = map.mDepth.data() + size_t(y) * size_t(map.mBlocksX);
                        float* farRow = map.mFar.data() + size_t(y) * size_t(map.mBlocksX);
                        for (int x = f.bx0; x <= f.bx1; ++x) {
                            row[x] = std::min(row[x], f.depth);
                            farRow[x] = std::max(farRow[x], f.far);
                        }
                    }
                }
        }
    });
    return map;
}

bool StartDepthMap::allEmpty(int x0, int y0, int x1, int y1) const
{
    for (int by = y0 >> kLog2Block; by <= (y1 - 1) >> kLog2Block; ++by)
        for (int bx = x0 >> kLog2Block; bx <= (x1 - 1) >> kLog2Block; ++bx)
            if (mDepth[size_t(by) * size_t(mBlocksX) + size_t(bx)] != std::numeric_limits<float>::infinity())
                return false;
    return true;
}

} // namespace vdbvox
