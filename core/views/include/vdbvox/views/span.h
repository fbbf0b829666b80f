// views/span.h — what a view's march() reports, and the voxel DDA they share.
//
// Runs on: host and device.
// A Span is a stretch [t0, t1) of a ray inside one uniform non-empty region: a
// single voxel for the dense view, possibly a whole uniform node for a
// hierarchical one.  `enteredAxis` is the axis of the cube face through which
// the ray entered the region (-1 when the ray starts inside it): the thesis's
// cube-face normal is -sign(dir[axis]) along that axis.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/base/voxel.h"

#include <cfloat>
#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct Span {
    float t0 = 0.0f;
    float t1 = 0.0f;
    Rgba8 value;
    int8_t enteredAxis = -1;
    Coord voxel; ///< the first voxel of the span (for normals and shadows)
};

/// Whether a visitor looks at nothing but the first span (first hit, binary
/// shadow occlusion): it declares `static constexpr bool kFirstSpanOnly = true`.
/// A view may then report the voxels of a uniform cell one by one (the first
/// span starts at the same voxel and time either way), which compositing
/// visitors must not see: their sums would round differently.
template <class V, class = void>
struct StopsAtFirstSpan : std::false_type {};
template <class V>
struct StopsAtFirstSpan<V, std::void_t<decltype(V::kFirstSpanOnly)>> : std::bool_constant<V::kFirstSpanOnly> {};

/// Time at which a ray crosses the plane `face` of one axis.  Every traversal
/// in the project computes crossings with exactly this expression (never by
/// accumulating increments), so two views walking the same voxels make the
/// same decisions bit for bit, ties included.
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE float faceCrossing(float face, float origin, float invDir)
{
    return (face - origin) * invDir;
}

/// Voxel walk (Amanatides & Woo 1987).  Index-space voxel c covers [c, c+1).
/// Ties between axes go to the lowest axis index.
struct DdaState {
    int32_t c[3] = {0, 0, 0};
    int32_t step[3] = {0, 0, 0};
    float o[3] = {0.0f, 0.0f, 0.0f};
    float inv[3] = {0.0f, 0.0f, 0.0f};
    float tMax[3] = {FLT_MAX, FLT_MAX, FLT_MAX}; ///< t at which the ray crosses the next boundary per axis
    float t = 0.0f;
    int8_t enteredAxis = -1;

    /// Starts at parameter t0 (the ray's entry into `box`); the first voxel is
    /// clamped into the box so rounding at the entry face cannot skip it.
    VDBVOX_HOSTDEV void start(const Ray& ray, float t0, const CoordBBox& box)
    {
        t = t0;
        float bestEntry = -FLT_MAX;
        for (int a = 0; a < 3; ++a) {
            const float d = axisOf(ray.dir, a);
            o[a] = axisOf(ray.origin, a);
            int32_t ci = int32_t(floorf(o[a] + d * t0));
            const int32_t lo = box.min[a], hi = box.max[a];
            ci = ci < lo ? lo : (ci > hi ? hi : ci);
            c[a] = ci;
            if (d != 0.0f) {
                inv[a] = 1.0f / d;
                step[a] = d > 0.0f ? 1 : -1;
                tMax[a] = faceCrossing(float(d > 0.0f ? ci + 1 : ci), o[a], inv[a]);
                // The face the ray entered the box through is the axis whose
                // slab entry is latest; if t0 is the ray start (inside), none.
                const float entry = faceCrossing(d > 0.0f ? float(lo) : float(hi) + 1.0f, o[a], inv[a]);
                if (entry > bestEntry) {
                    bestEntry = entry;
                    enteredAxis = int8_t(a);
                }
            } else {
                inv[a] = 0.0f;
                step[a] = 0;
                tMax[a] = FLT_MAX;
            }
        }
        if (bestEntry < ray.tmin) enteredAxis = -1;
    }

    /// Starts at voxel `voxel` at parameter t0, without a bounding box: used to
    /// walk the voxels inside one uniform span.
    VDBVOX_HOSTDEV void startAt(const Ray& ray, float t0, const Coord& voxel)
    {
        t = t0;
        enteredAxis = -1;
        for (int a = 0; a < 3; ++a) {
            const float d = axisOf(ray.dir, a);
            o[a] = axisOf(ray.origin, a);
            c[a] = voxel[a];
            if (d != 0.0f) {
                inv[a] = 1.0f / d;
                step[a] = d > 0.0f ? 1 : -1;
                tMax[a] = faceCrossing(float(d > 0.0f ? c[a] + 1 : c[a]), o[a], inv[a]);
            } else {
                inv[a] = 0.0f;
                step[a] = 0;
                tMax[a] = FLT_MAX;
            }
        }
    }

    /// Moves to the next voxel along the ray (no bounds).
    VDBVOX_HOSTDEV void step1()
    {
        int a = 0;
        if (tMax[1] < tMax[a]) a = 1;
        if (tMax[2] < tMax[a]) a = 2;
        t = tMax[a];
        c[a] += step[a];
        tMax[a] = faceCrossing(float(step[a] > 0 ? c[a] + 1 : c[a]), o[a], inv[a]);
        enteredAxis = int8_t(a);
    }

    VDBVOX_HOSTDEV float nextT() const
    {
        const float m = tMax[0] < tMax[1] ? tMax[0] : tMax[1];
        return m < tMax[2] ? m : tMax[2];
    }

    /// Moves to the next voxel; false when it leaves `box`.
    VDBVOX_HOSTDEV bool advance(const CoordBBox& box)
    {
        step1();
        const int a = enteredAxis;
        return c[a] >= box.min[a] && c[a] <= box.max[a];
    }
};

} // namespace vdbvox
