// camera.cpp — camera orientation and primary-ray generators (host).
#include "vdbvox/render/camera.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/transform.h"

#include <cmath>

namespace vdbvox {

namespace {}

void Camera::lookAt(const DVec3& eye, const DVec3& target, const DVec3& up)
{
    const DVec3 f = target - eye;
    VDBVOX_CHECK(glm::length(f) > 0.0, "camera look-at target equals its position");
    mPosition = eye;
    mForward = glm::normalize(f);
    DVec3 r = glm::cross(mForward, up);
    if (glm::length(r) < 1e-9) {
        // Looking straight along `up`: any perpendicular will do for the roll.
        r = glm::cross(mForward, std::abs(mForward.x) < 0.9 ? DVec3(1, 0, 0) : DVec3(0, 0, 1));
    }
    mRight = glm::normalize(r);
    mUp = glm::cross(mRight, mForward);
}

void Camera::setRotation(double yawDeg, double pitchDeg, double rollDeg)
{
    const double y = yawDeg * kDegreesToRadians, p = pitchDeg * kDegreesToRadians, r = rollDeg * kDegreesToRadians;
    // Forward for (yaw, pitch): start at -Z, pitch up about X, then yaw about Y.
    const DVec3 f(-std::sin(y) * std::cos(p), std::sin(p), -std::cos(y) * std::cos(p));
    const DVec3 right0(std::cos(y), 0.0, -std::sin(y));
    const DVec3 up0 = glm::cross(right0, f);
    mForward = glm::normalize(f);
    mRight = glm::normalize(right0 * std::cos(r) + up0 * std::sin(r));
    mUp = glm::normalize(glm::cross(mRight, mForward));
}

void Camera::setResolution(int width, int height)
{
    VDBVOX_CHECK(width > 0 && height > 0, "image size must be positive, got ", width, "x", height);
    mWidth = width;
    mHeight = height;
}

void Camera::setHorizontalFov(double degrees)
{
    VDBVOX_CHECK(degrees > 0.0 && degrees < 180.0, "field of view must be in (0, 180) degrees, got ", degrees);
    mHfovDeg = degrees;
}

double Camera::verticalFov() const
{
    const double halfH = std::tan(mHfovDeg * 0.5 * kDegreesToRadians);
    return 2.0 * std::atan(halfH / aspect()) / kDegreesToRadians;
}

void Camera::setOrthographic(double viewWidth)
{
    VDBVOX_CHECK(viewWidth >= 0.0 && std::isfinite(viewWidth), "orthographic view width must be >= 0, got ", viewWidth);
    mOrthoWidth = viewWidth;
}

RayGenerator Camera::rayGenerator() const
{
    // Perspective: the image plane at distance 1, half-width tan(hfov/2).
    // Orthographic: the image plane itself, half-width viewWidth/2.
    const double halfW = mOrthoWidth > 0.0 ? 0.5 * mOrthoWidth : std::tan(mHfovDeg * 0.5 * kDegreesToRadians);
    const double halfH = halfW / aspect();
    const DVec3 du = mRight * (2.0 * halfW / mWidth);
    const DVec3 dv = -mUp * (2.0 * halfH / mHeight);
    const DVec3 corner = (mOrthoWidth > 0.0 ? DVec3(0.0) : mForward) - mRight * halfW + mUp * halfH;
    RayGenerator g;
    g.origin = Vec3(mPosition);
    g.corner = Vec3(corner);
    g.du = Vec3(du);
    g.dv = Vec3(dv);
    g.forward = Vec3(mForward);
    g.orthographic = mOrthoWidth > 0.0 ? 1 : 0;
    return g;
}

RayGenerator Camera::rayGenerator(const Transform& xform) const
{
    // Index space is world space translated and uniformly scaled, so directions
    // only scale (and are renormalised per ray).
    RayGenerator g = rayGenerator();
    const double s = 1.0 / xform.voxelSize();
    g.origin = Vec3(xform.worldToIndex(mPosition));
    g.corner = Vec3(DVec3(g.corner) * s);
    g.du = Vec3(DVec3(g.du) * s);
    g.dv = Vec3(DVec3(g.dv) * s);
    g.forward = Vec3(DVec3(g.forward) * s);
    return g;
}

} // namespace vdbvox
