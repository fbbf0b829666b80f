// views/brick_band.h — per 8^3 brick of a brick grid, the slab between two
// parallel planes that holds every point at which a ray can take one of the
// brick's voxels through its contour.
//
// Runs on: host and device (the type and its interval; the CPU renderer
// builds the table, render/accel/brick_bands.h).  A voxel with a contour
// (views/normal_view.h) is taken only by a ray that meets its slab inside
// its cube; a conservative voxelization keeps the voxels a surface only
// grazes, so a ray near a surface crosses one to three such voxels before
// the one it takes, and each is a step of the walk (the stored normals'
// cost: 1.60 steps per pixel against 1.10 with face normals on the bunny at
// 512^3).  The union of a brick's contour pieces (and of the whole cubes of
// its voxels without one) lies between two planes of a normal u, the
// brick's mean normal: lo <= u . (x - centre) <= hi, centre the brick's
// middle.  A walk entering the brick skips straight to the voxel it
// occupies where it enters that band, and leaves the brick once past it:
// every voxel it skips lies before or after the band and is one its contour
// would pass over.  The voxel it lands on, its entry parameter and entered
// axis are those the voxel DDA would reach there (the same crossings), so
// the image is unchanged; only steps go (brick_march.h, marchBrickGrid, and
// the SIMD lanes of render/src/packet_march.h, which must agree step for
// step).
#pragma once

#include "vdbvox/base/platform.h"

#include <cfloat>
#include <cmath>
#include <cstdint>

namespace vdbvox {

/// One brick's band: unit normal u and the range [lo, hi] of u . (x - c)
/// over the voxels it may take, c = the brick's corner + 4 on each axis.
/// lo > hi: no band (every ray walks the brick voxel by voxel).
struct BrickBand {
    float u[3];
    float lo, hi;

    VDBVOX_HOSTDEV bool enabled() const { return lo <= hi; }
    /// No band.
    VDBVOX_HOSTDEV static constexpr BrickBand none() { return {{0.0f, 0.0f, 0.0f}, 1.0f, -1.0f}; }
};

/// Host: `band`'s range set to [lo, hi], sums taken in double, as floats
/// rounded outwards (a band never shrinks by its rounding).
inline void setBandRange(BrickBand& band, double lo, double hi)
{
    const float flo = float(lo), fhi = float(hi);
    band.lo = double(flo) <= lo ? flo : std::nextafter(flo, -INFINITY);
    band.hi = double(fhi) >= hi ? fhi : std::nextafter(fhi, INFINITY);
}

/// The parameters [t0, t1] over which a ray (origin o, direction d, walking
/// up to tEnd) lies in `band` of the brick at `corner`, the band grown by a
/// margin for the float rounding of the ray's points (the contour test's
/// and this one's): 0.01 voxels, plus 1e-6 of the coordinates' magnitude.
/// False where the ray is parallel to the band and outside it.  The SIMD
/// lanes compute the same operations in the same order (packet_march.h).
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE bool bandInterval(const BrickBand& band, const int32_t corner[3], const float o[3],
                                                    const float d[3], float tEnd, float& t0, float& t1)
{
    float s0 = 0.0f, sd = 0.0f;
    for (int a = 0; a < 3; ++a) {
        const float c = float(corner[a]) + 4.0f;
        s0 = a == 0 ? band.u[a] * (o[a] - c) : s0 + band.u[a] * (o[a] - c);
        sd = a == 0 ? band.u[a] * d[a] : sd + band.u[a] * d[a];
    }
    const float margin = 0.01f + 1e-6f * (((fabsf(o[0]) + fabsf(o[1])) + fabsf(o[2])) + fabsf(tEnd));
    const float lo = band.lo - margin, hi = band.hi + margin;
    if (fabsf(sd) < 1e-20f) {
        t0 = -FLT_MAX;
        t1 = FLT_MAX;
        return s0 >= lo && s0 <= hi;
    }
    const float inv = 1.0f / sd;
    const float ta = (lo - s0) * inv, tb = (hi - s0) * inv;
    t0 = ta < tb ? ta : tb;
    t1 = ta < tb ? tb : ta;
    return true;
}

} // namespace vdbvox
