// light.h — the thesis's point light: position, colour, intensity, radius.
//
// Runs on: host and device (plain value).
// Radiance arriving from the light at distance d is
//   colour * intensity * falloff(d),  falloff = (1 - d / radius)^2 clamped at 0,
// so `radius` is the light's radius of influence; radius <= 0 means unlimited
// (falloff 1).  The smooth quadratic edge avoids a visible ring at d = radius.
#pragma once

#include "vdbvox/base/math.h"

#include <type_traits>

namespace vdbvox {

struct PointLight {
    Vec3 position{0.0f};
    Vec3 colour{1.0f, 1.0f, 1.0f}; ///< linear RGB
    float intensity = 1.0f;
    float radius = 0.0f; ///< radius of influence (same units as position); <= 0: unlimited

    VDBVOX_HOSTDEV float falloff(float distance) const
    {
        if (radius <= 0.0f) return 1.0f;
        const float f = 1.0f - distance / radius;
        return f > 0.0f ? f * f : 0.0f;
    }

    /// The Lambert term this light gives a surface at p with normal n
    /// (intensity x falloff x n.l, before colour and shadows), and the unit
    /// direction and distance to the light for a shadow ray.  0 when the
    /// surface faces away, is out of reach, or sits on the light.  The voxel
    /// kernel and the Embree baseline both shade with it, so they agree.
    VDBVOX_HOSTDEV float lambert(const Vec3& p, const Vec3& n, Vec3& toLight, float& distance) const
    {
        toLight = position - p;
        distance = glm::length(toLight);
        if (distance <= 0.0f) return 0.0f;
        toLight /= distance;
        const float ndotl = glm::dot(n, toLight);
        if (ndotl <= 0.0f) return 0.0f;
        const float f = falloff(distance);
        return f > 0.0f ? intensity * f * ndotl : 0.0f;
    }
};
static_assert(std::is_trivially_copyable_v<PointLight>);

} // namespace vdbvox
