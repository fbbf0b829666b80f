// framing.cpp — default camera and light for a box (host).
#include "vdbvox/render/framing.h"

#include <algorithm>
#include <cmath>

namespace vdbvox {

Camera autoFrameCamera(const WorldBox& box, int width, int height, double hfovDegrees)
{
    Camera cam(width, height, hfovDegrees);
    cam.setResolution(width, height);
    cam.setHorizontalFov(hfovDegrees);
    const DVec3 centre = (box.lo + box.hi) * 0.5;
    const double radius = std::max(1e-9, 0.5 * glm::length(box.hi - box.lo));
    const double halfFov = 0.5 * std::min(cam.horizontalFov(), cam.verticalFov()) * kPi / 180.0;
    const double distance = radius / std::sin(halfFov) * 1.02;
    const DVec3 dir = glm::normalize(DVec3(0.55, 0.45, 1.0));
    cam.lookAt(centre + dir * distance, centre);
    return cam;
}

PointLight autoLight(const WorldBox& box, const Camera& camera)
{
    const double radius = 0.5 * glm::length(box.hi - box.lo);
    PointLight l;
    l.position = Vec3(camera.position() + camera.up() * (1.5 * radius) - camera.right() * (1.0 * radius));
    l.colour = Vec3(1.0f);
    l.intensity = 0.9f;
    l.radius = 0.0f;
    return l;
}

} // namespace vdbvox
