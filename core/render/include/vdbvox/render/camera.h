// camera.h — the pinhole camera of the thesis.
//
// Runs on: host.  Position, orientation (set by Euler rotation or by
// look-at), horizontal field of view in degrees and image resolution; the
// aspect ratio follows from the resolution.  It looks down its local -Z axis
// with +Y up (the OpenGL convention).  Kernels never see a Camera: it hands
// them a RayGenerator (base/ray_generator.h) in the volume's index space.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/base/ray_generator.h"

namespace vdbvox {

class Transform;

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
