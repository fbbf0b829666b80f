// views/light_clearance.h — per point light, how far from the light the line
// towards a point is sure to meet no voxel, so that a shadow ray from the
// point can stop that far short of the light.
//
// Runs on: host and device (trivially copyable; read by the render kernels'
// SurfaceShader).  Built on the host by LightClearanceMap
// (render/accel/light_clearance.h) from the start-depth map of a camera at
// the light: per block of 2x2 pixels of the light's image, the smallest
// distance from the light to any occupied cube (grown by a rounding margin)
// whose footprint touches the block.  Every point of the line from the light to p
// projects where p does, so an occupied voxel on that line lies at least
// clearance(p) from the light — and a shadow ray from p, which walks towards
// the light, meets nothing once it is closer than that.  Its answer is
// unchanged; only the empty stretch before the light goes unwalked, which on
// the bunny was half of a shadow ray's steps: most shadow rays leave the
// surface into the open, where the walk crossed empty cubes to the bounds.
// A default view knows nothing (clearance 0), as for points outside the
// light's image or behind it.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/platform.h"
#include "vdbvox/base/ray_generator.h"

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct LightClearanceView {
    /// Blocks per side of a tile: 4 x 4 blocks are 16 floats, one cache line.
    static constexpr int32_t kTile = 4;
    /// blocksX x blocksY distances from the light, in tiles of kTile x kTile
    /// blocks (row by row inside a tile, tiles row by row: indexOf).  A
    /// shadow ray looks up the block of its hit, and a camera tile's hits
    /// fall along a line across the light's image; rows of blocks gave each
    /// lookup a line of its own — a cache miss that was a third of setting
    /// a shadow ray up — where a tile serves a patch of neighbours.
    const float* depth = nullptr;
    int32_t blocksX = 0, blocksY = 0;
    int32_t tilesX = 0;            ///< tiles per row
    int32_t width = 0, height = 0; ///< the light's image in pixels
    int32_t log2Block = 2;
    /// The light's camera as a projection (its origin is the light): the
    /// one the map's splats used, in floats.
    PixelProjection<float> projection;

    VDBVOX_HOSTDEV bool enabled() const { return depth != nullptr; }

    /// A distance from the light within which the line from the light to p
    /// meets no voxel; 0 where nothing is known.
    VDBVOX_HOSTDEV float clearance(const Vec3& p) const
    {
        if (!depth) return 0.0f;
        float x = 0.0f, y = 0.0f;
        if (!projection.project(p, x, y)) return 0.0f; // behind the light's image plane
        if (!(x > -0.5f && y > -0.5f && x < float(width) - 0.5f && y < float(height) - 0.5f)) return 0.0f;
        const int32_t px = int32_t(floorf(x + 0.5f)), py = int32_t(floorf(y + 0.5f));
        return depth[indexOf(px >> log2Block, py >> log2Block)];
    }

    /// Where block (bx, by) lies in `depth`.
    VDBVOX_HOSTDEV size_t indexOf(int32_t bx, int32_t by) const
    {
        const size_t tile = size_t(by / kTile) * size_t(tilesX) + size_t(bx / kTile);
        return tile * size_t(kTile * kTile) + size_t((by % kTile) * kTile + bx % kTile);
    }

    /// The end of a shadow ray from near p (within 1e-3 of it) towards the
    /// light, `distance` away: where it comes within clearance(p) of the
    /// light, with a margin for the rounding of the ray's own points; <= 0
    /// when the whole way is clear.
    VDBVOX_HOSTDEV float shadowRayEnd(const Vec3& p, float distance) const
    {
        const float clear = clearance(p);
        if (!(clear > 0.0f)) return distance;
        const float end = (distance - clear) + (0.01f + 1e-5f * distance);
        return end < distance ? end : distance;
    }
};
static_assert(std::is_trivially_copyable_v<LightClearanceView>);

} // namespace vdbvox
