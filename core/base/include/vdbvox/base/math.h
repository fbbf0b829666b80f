// math.h — the project's one entry point to GLM, with the few helpers GLM lacks.
//
// Runs on: host and device.  GLM marks its functions __host__ __device__ itself
// when compiled by nvcc, so glm::vec3 maths is usable inside kernels.
#pragma once

#include "vdbvox/base/platform.h"

#include <glm/glm.hpp>

#include <cstdint>

namespace vdbvox {

/// Pi, the one spelling of it in the project.
constexpr double kPi = 3.14159265358979323846;
/// Degrees to radians.
constexpr double kDegreesToRadians = kPi / 180.0;

/// `n` rounded up to a multiple of `alignment` (a power of two).
VDBVOX_HOSTDEV constexpr uint64_t alignUp(uint64_t n, uint64_t alignment)
{
    return (n + alignment - 1) & ~(alignment - 1);
}

using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using DVec3 = glm::dvec3;

/// Component of v along axis 0, 1 or 2 (GLM's operator[] is not constexpr-safe on device).
VDBVOX_HOSTDEV inline float axisOf(const Vec3& v, int axis)
{
    return axis == 0 ? v.x : (axis == 1 ? v.y : v.z);
}

} // namespace vdbvox
