// ray.h — a ray with its parametric interval, and the slab test against a box.
//
// Runs on: host and device.  Directions need not be normalised; t is measured
// in units of the direction's length.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"

#include <cfloat>

namespace vdbvox {

struct Ray {
    Vec3 origin{0.0f};
    Vec3 dir{0.0f, 0.0f, -1.0f};
    float tmin = 0.0f;
    float tmax = FLT_MAX;

    VDBVOX_HOSTDEV Vec3 at(float t) const { return origin + dir * t; }
};

/// Clips [ray.tmin, ray.tmax] to the axis-aligned box [lo, hi]; false if it misses.
/// Division by a zero direction component gives +-inf, which the min/max logic
/// handles (IEEE), except for the 0*inf case guarded below.
VDBVOX_HOSTDEV inline bool clipRayToBox(const Ray& ray, const Vec3& lo, const Vec3& hi, float& t0, float& t1)
{
    t0 = ray.tmin;
    t1 = ray.tmax;
    for (int a = 0; a < 3; ++a) {
        const float o = axisOf(ray.origin, a);
        const float d = axisOf(ray.dir, a);
        const float l = axisOf(lo, a), h = axisOf(hi, a);
        if (d == 0.0f) {
            if (o < l || o > h) return false;
            continue;
        }
        const float inv = 1.0f / d;
        float tn = (l - o) * inv, tf = (h - o) * inv;
        if (tn > tf) {
            const float s = tn;
            tn = tf;
            tf = s;
        }
        t0 = tn > t0 ? tn : t0;
        t1 = tf < t1 ? tf : t1;
        if (t0 > t1) return false;
    }
    return true;
}

/// Index-space box of an inclusive voxel box: [min, max+1).
VDBVOX_HOSTDEV inline void indexBoxCorners(const CoordBBox& b, Vec3& lo, Vec3& hi)
{
    lo = Vec3(float(b.min.x), float(b.min.y), float(b.min.z));
    hi = Vec3(float(b.max.x) + 1.0f, float(b.max.y) + 1.0f, float(b.max.z) + 1.0f);
}

} // namespace vdbvox
