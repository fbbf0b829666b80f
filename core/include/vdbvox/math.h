// math.h — the project's one entry point to GLM, with the few helpers GLM lacks.
//
// Runs on: host and device.  GLM marks its functions __host__ __device__ itself
// when compiled by nvcc, so glm::vec3 maths is usable inside kernels.
#pragma once

#include "vdbvox/platform.h"

#include <glm/glm.hpp>

namespace vdbvox {

using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using DVec3 = glm::dvec3;

/// Component of v along axis 0, 1 or 2 (GLM's operator[] is not constexpr-safe on device).
VDBVOX_HOSTDEV inline float axisOf(const Vec3& v, int axis)
{
    return axis == 0 ? v.x : (axis == 1 ? v.y : v.z);
}

} // namespace vdbvox
