// camera.h — the pinhole camera of the thesis and the per-frame ray generator.
//
// Camera runs on the host: position, orientation (set by Euler rotation or by
// look-at), horizontal field of view in degrees and image resolution; the
// aspect ratio follows from the resolution.  It looks down its local -Z axis
// with +Y up (the OpenGL convention).
// RayGenerator is the trivially copyable form handed to render kernels (host
// and device): one primary ray through the centre of each pixel.
#pragma once

#include "vdbvox/math.h"
#include "vdbvox/ray.h"

#include <type_traits>

namespace vdbvox {

class Transform;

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

class Camera {
public:
    Camera() = default;
    Camera(int width, int height, double hfovDegrees) : mWidth(width), mHeight(height), mHfovDeg(hfovDegrees) {}

    /// Places the camera at `eye` looking at `target`; `up` fixes the roll.
    void lookAt(const DVec3& eye, const DVec3& target, const DVec3& up = DVec3(0, 1, 0));
    /// Orientation from Euler angles in degrees: yaw about world +Y, then pitch
    /// about the camera's X, then roll about its view axis.  (0,0,0) looks down -Z.
    void setRotation(double yawDeg, double pitchDeg, double rollDeg);
    void setPosition(const DVec3& p) { mPosition = p; }
    void setResolution(int width, int height);
    void setHorizontalFov(double degrees);
    /// Parallel projection showing `viewWidth` world units across the image
    /// (the height follows the aspect); 0 returns to perspective.
    void setOrthographic(double viewWidth);
    bool isOrthographic() const { return mOrthoWidth > 0.0; }
    double orthographicWidth() const { return mOrthoWidth; }

    const DVec3& position() const { return mPosition; }
    const DVec3& forward() const { return mForward; }
    const DVec3& up() const { return mUp; }
    const DVec3& right() const { return mRight; }
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    double horizontalFov() const { return mHfovDeg; }
    double aspect() const { return double(mWidth) / double(mHeight); }
    /// Vertical field of view implied by the horizontal one and the aspect ratio.
    double verticalFov() const;

    /// World-space primary ray through the centre of pixel (x, y).
    Ray primaryRay(int x, int y) const { return rayGenerator().ray(x, y); }
    /// The generator in world space.
    RayGenerator rayGenerator() const;
    /// The generator in the index space of `xform` (what kernels use).
    RayGenerator rayGenerator(const Transform& xform) const;

private:
    DVec3 mPosition{0.0, 0.0, 0.0};
    DVec3 mForward{0.0, 0.0, -1.0};
    DVec3 mUp{0.0, 1.0, 0.0};
    DVec3 mRight{1.0, 0.0, 0.0};
    int mWidth = 640;
    int mHeight = 480;
    double mHfovDeg = 60.0;
    double mOrthoWidth = 0.0;
};

} // namespace vdbvox
