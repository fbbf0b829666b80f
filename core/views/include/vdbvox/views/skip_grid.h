// views/skip_grid.h — a coarse distance grid that lets a ray jump empty space.
//
// Runs on: host and device.  The grid divides index space into cubes of
// 2^log2Cell voxels (aligned to `origin`) and stores, per cube, the Chebyshev
// distance in cubes to the nearest cube that may hold a voxel (0: it may; 255:
// 255 or more) — the "proximity clouds" of Cohen & Sheffer (1994).  A ray at a
// point in a cube of distance D >= 2 has no voxel within (D - 1) cubes in any
// axis, so it can move that far in one step; it stops beside the first cube
// that may hold something, and the view's own march takes over from there.
//
// The grid only moves where a march starts, and only through empty space: the
// spans a march reports, their order and their values are unchanged (tests
// compare every mode with and without it bit for bit).  A default-constructed
// view (distance == nullptr) skips nothing.  The owner is vdbvox::SkipGrid
// (render/accel/skip_grid.h, host); the grid is built from a view
// that offers it (render/accel/view_acceleration.h).
#pragma once

#include "vdbvox/base/platform.h"
#include "vdbvox/base/ray.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct SkipGridView {
    const uint8_t* distance = nullptr; ///< dims[0] fastest, then dims[1], then dims[2]
    int32_t origin[3] = {0, 0, 0};     ///< voxel index of cube (0,0,0)'s minimum corner
    int32_t dims[3] = {0, 0, 0};
    int32_t log2Cell = 3;

    VDBVOX_HOSTDEV bool enabled() const { return distance != nullptr; }

    /// A lower bound on the L-infinity distance from point `p` to every voxel
    /// that may be occupied, all of which lie in the box [lo, hi] (the active
    /// bounds as index-space corners): the larger of the distance to that box
    /// and what the point's cube vouches for, (D - 1) cubes.  0 when unknown.
    VDBVOX_HOSTDEV float clearance(const Vec3& p, const Vec3& lo, const Vec3& hi) const
    {
        float gap = 0.0f;
        for (int a = 0; a < 3; ++a) {
            const float below = axisOf(lo, a) - axisOf(p, a), above = axisOf(p, a) - axisOf(hi, a);
            gap = below > gap ? below : gap;
            gap = above > gap ? above : gap;
        }
        if (!distance) return gap;
        int32_t idx[3];
        for (int a = 0; a < 3; ++a) {
            const float f = floorf(axisOf(p, a));
            if (!(f > -2.0e9f && f < 2.0e9f)) return gap;
            const int32_t v = int32_t(f) - origin[a];
            idx[a] = v >> log2Cell;
            if (v < 0 || idx[a] >= dims[a]) return gap;
        }
        const uint32_t D = distance[(int64_t(idx[2]) * dims[1] + idx[1]) * dims[0] + idx[0]];
        const float cubes = D <= 1u ? 0.0f : float(D - 1u) * float(int32_t(1) << log2Cell);
        return cubes > gap ? cubes : gap;
    }

    /// The parameter from which the ray may start marching: t itself or later,
    /// with no voxel between t and it and at least half a voxel of empty space
    /// around the point it names (so rounding that point to a voxel cannot land
    /// in an occupied one).  `steps` counts the jumps (they are traversal work).
    VDBVOX_HOSTDEV float skip(const Ray& ray, float t, float tEnd, uint32_t& steps) const
    {
        if (!distance) return t;
        const float d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
        const float o[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
        float longest = 0.0f; // the L-infinity length of one unit of t
        for (int a = 0; a < 3; ++a) {
            const float m = d[a] < 0.0f ? -d[a] : d[a];
            longest = m > longest ? m : longest;
        }
        if (!(longest > 0.0f)) return t;
        const float perVoxel = 1.0f / longest;
        const float cell = float(int32_t(1) << log2Cell);
        while (t < tEnd) {
            int32_t idx[3];
            for (int a = 0; a < 3; ++a) {
                const int32_t v = int32_t(floorf(o[a] + d[a] * t)) - origin[a];
                idx[a] = v >> log2Cell;                   // arithmetic shift: floor division for negatives too
                if (v < 0 || idx[a] >= dims[a]) return t; // outside the grid: no knowledge, no jump
            }
            const uint32_t D = distance[(int64_t(idx[2]) * dims[1] + idx[1]) * dims[0] + idx[0]];
            if (D <= 1u) return t;
            ++steps;
            // The point is inside its cube, so every voxel of a cube D cubes away
            // is at least (D - 1) cubes away in some axis; keep half a voxel.
            t += (float(D - 1u) * cell - 0.5f) * perVoxel;
        }
        return t;
    }
};
static_assert(std::is_trivially_copyable_v<SkipGridView>);

} // namespace vdbvox
