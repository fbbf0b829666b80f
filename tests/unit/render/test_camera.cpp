// test_camera.cpp — primary rays of the pinhole camera.
#include "vdbvox/render/camera.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/render/frame_params.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace vdbvox;

namespace {
double angleBetween(const Vec3& a, const Vec3& b)
{
    return std::acos(std::clamp(double(glm::dot(glm::normalize(a), glm::normalize(b))), -1.0, 1.0)) * 180.0 / kPi;
}
} // namespace

TEST(Camera, CentrePixelLooksForward)
{
    Camera cam(101, 51, 60.0);
    cam.lookAt(DVec3(1, 2, 3), DVec3(1, 2, -7));
    const Ray r = cam.primaryRay(50, 25); // odd sizes: the exact centre pixel
    EXPECT_NEAR(r.dir.x, 0.0f, 1e-6f);
    EXPECT_NEAR(r.dir.y, 0.0f, 1e-6f);
    EXPECT_NEAR(r.dir.z, -1.0f, 1e-6f);
    EXPECT_FLOAT_EQ(r.origin.y, 2.0f);
}

TEST(Camera, HorizontalFovSpansTheImageWidth)
{
    const int w = 200, h = 100;
    Camera cam(w, h, 90.0);
    cam.lookAt(DVec3(0, 0, 0), DVec3(0, 0, -1));
    // Pixel centres sit half a pixel inside the edges, so the angle between the
    // two edge pixels' rays is slightly under the FOV; compute it exactly.
    const double halfW = std::tan(45.0 * kPi / 180.0);
    const double edge = halfW * (1.0 - 1.0 / w);
    const double expected = 2.0 * std::atan(edge) * 180.0 / kPi;
    EXPECT_NEAR(angleBetween(cam.primaryRay(0, h / 2).dir, cam.primaryRay(w - 1, h / 2).dir), expected, 1e-3);
    // Left of the image is -X for a camera looking down -Z with +Y up.
    EXPECT_LT(cam.primaryRay(0, h / 2).dir.x, 0.0f);
    EXPECT_GT(cam.primaryRay(0, 0).dir.y, 0.0f); // row 0 is the top
}

TEST(Camera, AspectFollowsResolution)
{
    Camera cam(400, 200, 90.0);
    EXPECT_DOUBLE_EQ(cam.aspect(), 2.0);
    EXPECT_NEAR(cam.verticalFov(), 2.0 * std::atan(0.5) * 180.0 / kPi, 1e-9);
}

TEST(Camera, RotationYawTurnsLeft)
{
    Camera cam(64, 64, 60.0);
    cam.setRotation(90.0, 0.0, 0.0); // yaw +90 about +Y: -Z turns to -X
    EXPECT_NEAR(cam.forward().x, -1.0, 1e-9);
    EXPECT_NEAR(cam.forward().z, 0.0, 1e-9);
    cam.setRotation(0.0, 90.0, 0.0); // pitch up
    EXPECT_NEAR(cam.forward().y, 1.0, 1e-9);
}

TEST(Camera, IndexSpaceRaysHitTheSameWorldPoints)
{
    Camera cam(32, 24, 50.0);
    cam.lookAt(DVec3(3, 4, 5), DVec3(0, 0, 0));
    const Transform xform(0.25, DVec3(-2, -1, 0.5));
    const RayGenerator world = cam.rayGenerator();
    const RayGenerator index = cam.rayGenerator(xform);
    const Ray rw = world.ray(7, 11), ri = index.ray(7, 11);
    // Walk 3 world units along the world ray; the index ray reaches the same
    // point after 3 / voxelSize index units.
    const DVec3 pw(rw.at(3.0f));
    const DVec3 pi = xform.indexToWorld(DVec3(ri.at(float(3.0 / 0.25))));
    EXPECT_NEAR(glm::length(pw - pi), 0.0, 1e-4);
}

TEST(Camera, BadResolutionOrFovRejected)
{
    Camera cam;
    EXPECT_THROW(cam.setResolution(0, 10), std::runtime_error);
    EXPECT_THROW(cam.setHorizontalFov(180.0), std::runtime_error);
    EXPECT_THROW(cam.lookAt(DVec3(1), DVec3(1)), std::runtime_error);
}

// A frame refuses an eye whose index-space rays cannot resolve a voxel (more
// than 2^22 voxels off: the float points round by half a voxel), naming the
// distance; one just inside is taken.
TEST(Camera, AnEyeTooFarForFloatRaysIsRefused)
{
    const Transform xform(0.001, DVec3(0.0));
    RenderSettings s;
    s.camera = Camera(32, 24, 0.01);
    s.camera.lookAt(DVec3(0.0, 0.0, 4000.0), DVec3(0.0)); // 4e6 voxels
    EXPECT_NO_THROW(makeFrameParams(s, xform));
    s.camera.lookAt(DVec3(0.0, 0.0, 4300.0), DVec3(0.0)); // 4.3e6 voxels
    try {
        makeFrameParams(s, xform);
        FAIL() << "an eye 4.3e6 voxels off must be refused";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("4300000 voxels"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("--fov"), std::string::npos) << e.what();
    }
}
