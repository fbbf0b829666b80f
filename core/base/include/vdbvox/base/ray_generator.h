// ray_generator.h — one primary ray through the centre of each pixel.
//
// Runs on: host and device.  Trivially copyable: the form in which a camera
// reaches render kernels and the per-frame acceleration (the start-depth map
// projects cubes with it), already in the volume's index space.  It lives in
// base, not beside the Camera that makes it, because the acceleration below
// the renderer needs it and must not depend on the renderer.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/ray.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// Primary-ray generator.  Perspective: every ray starts at `origin` with
/// direction corner + (x + 0.5) du + (y + 0.5) dv.  Orthographic: rays share
/// the direction `forward` and start at origin + corner + (x + 0.5) du +
/// (y + 0.5) dv.  Pixel (0,0) is the top-left of the image.
struct RayGenerator {
    Vec3 origin{0.0f};
    Vec3 corner{0.0f}; ///< to the top-left image corner (direction, or offset when orthographic)
    Vec3 du{0.0f};     ///< step per pixel to the right
    Vec3 dv{0.0f};     ///< step per pixel downwards
    Vec3 forward{0.0f, 0.0f, -1.0f};
    int32_t orthographic = 0;

    VDBVOX_HOSTDEV Ray ray(int x, int y) const
    {
        Ray r;
        const Vec3 v = corner + du * (float(x) + 0.5f) + dv * (float(y) + 0.5f);
        if (orthographic) {
            r.origin = origin + v;
            r.dir = glm::normalize(forward);
        } else {
            r.origin = origin;
            r.dir = glm::normalize(v);
        }
        r.tmin = 0.0f;
        return r;
    }
};
static_assert(std::is_trivially_copyable_v<RayGenerator>);

} // namespace vdbvox
