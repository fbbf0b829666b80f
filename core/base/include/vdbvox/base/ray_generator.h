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

/// The inverse of a perspective RayGenerator: where on the image a point
/// appears, as continuous pixel coordinates (pixel x's ray passes through
/// coordinate x).  The start-depth maps project with T = double on the host
/// (render/accel/start_depth.h); the kernels read a light's clearance map
/// with the float copy (views/light_clearance.h), the same arithmetic.
/// Reciprocals, so that a point costs one division: the maps' footprints
/// keep an eighth of a pixel of slack, far above the ulps multiplying by
/// them changes.
template <class T>
struct PixelProjection {
    using V = glm::vec<3, T>;
    V origin{T(0)}, corner{T(0)}, du{T(0)}, dv{T(0)};
    V normal{T(0)};                       ///< du x dv, pointing away from the eye (towards the scene)
    T invCornerDotNormal = T(0);          ///< 1 / (corner . normal)
    T g00 = T(0), g01 = T(0), g11 = T(0); ///< the Gram matrix of du, dv
    T invDet = T(0);                      ///< 1 / its determinant
    bool valid = false;                   ///< a perspective generator with a proper image plane

    static PixelProjection of(const RayGenerator& r)
    {
        PixelProjection p;
        p.origin = V(r.origin);
        p.corner = V(r.corner);
        p.du = V(r.du);
        p.dv = V(r.dv);
        p.normal = glm::cross(p.du, p.dv);
        if (glm::dot(p.normal, p.corner) < T(0)) p.normal = -p.normal;
        const T cornerDotNormal = glm::dot(p.corner, p.normal);
        p.g00 = glm::dot(p.du, p.du);
        p.g01 = glm::dot(p.du, p.dv);
        p.g11 = glm::dot(p.dv, p.dv);
        const T det = p.g00 * p.g11 - p.g01 * p.g01;
        p.valid = !r.orthographic && cornerDotNormal > T(0) && det > T(0);
        p.invCornerDotNormal = T(1) / cornerDotNormal;
        p.invDet = T(1) / det;
        return p;
    }
    /// The same projection in another precision (each figure rounded once).
    template <class U>
    static PixelProjection from(const PixelProjection<U>& o)
    {
        PixelProjection p;
        p.origin = V(o.origin);
        p.corner = V(o.corner);
        p.du = V(o.du);
        p.dv = V(o.dv);
        p.normal = V(o.normal);
        p.invCornerDotNormal = T(o.invCornerDotNormal);
        p.g00 = T(o.g00);
        p.g01 = T(o.g01);
        p.g11 = T(o.g11);
        p.invDet = T(o.invDet);
        p.valid = o.valid;
        return p;
    }

    /// False when `point` is not in front of the eye.
    VDBVOX_HOSTDEV bool project(const V& point, T& x, T& y) const
    {
        const V rel = point - origin;
        const T s = glm::dot(rel, normal) * invCornerDotNormal;
        if (!(s > T(1e-9))) return false;
        const V q = rel * (T(1) / s) - corner; // = du (x + 0.5) + dv (y + 0.5)
        const T a = glm::dot(q, du), b = glm::dot(q, dv);
        x = (g11 * a - g01 * b) * invDet - T(0.5);
        y = (g00 * b - g01 * a) * invDet - T(0.5);
        return true;
    }
};
static_assert(std::is_trivially_copyable_v<PixelProjection<float>>);

} // namespace vdbvox
