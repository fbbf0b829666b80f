// test_embree_renderer.cpp — the polygon baseline against the voxel renderer
// and analytic shadows.
#include "vdbvox/render/cpu_renderer.h"
#include "test_util.h"
#include "unit/render/render_fixtures.h"

#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/render/heatmap.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace vdbvox;

// The polygon baseline and the voxels of the same sphere: silhouettes agree
// to within one projected voxel (the voxel outline deviates from the sphere
// by under a voxel; the 64x128 polyhedron by far less).
TEST(EmbreeRenderer, SilhouetteMatchesTheVoxelisedSphere)
{
    const int res = 128, w = 256, h = 256;
    const double R = 0.5, D = 4.0, fov = 30.0;
    const Mesh sphere = test::uvSphere(DVec3(0.0), R, 64, 128);
    RenderSettings s = test::lookAtSettings(w, h, fov, DVec3(0, 0, D), DVec3(0, 0, 0));
    const RenderResult polygons = EmbreeRenderer(sphere).render(s);
    DenseVolume vol = test::denseGrid(res);
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.5")), Rgba8(200, 200, 200, 255));
    const RenderResult voxels = CpuRenderer().render(vol.view(), vol.transform(), s);
    const double f = (w / 2.0) / std::tan(fov / 2.0 * kPi / 180.0);
    const double voxelPixels = f * (2.0 / res) / (D - R);
    const double rp = std::sqrt(double(test::coveredPixels(polygons.image)) / kPi);
    const double rv = std::sqrt(double(test::coveredPixels(voxels.image)) / kPi);
    EXPECT_NEAR(rp, rv, voxelPixels);
    EXPECT_NEAR(rp, f * std::tan(std::asin(R / D)), 0.5) << "the polyhedron's own silhouette is nearly exact";
    s.mode = RenderMode::Accumulate;
    EXPECT_THROW(EmbreeRenderer(sphere).render(s), Error);
}

TEST(EmbreeRenderer, ShadowRaysDarkenTheFloorUnderABlocker)
{
    // A floor quad at y = -0.6 and a ball above it, lit from straight above:
    // the floor point under the ball is in its shadow.
    Mesh scene = test::uvSphere(DVec3(0.0), 0.3, 32, 64);
    const uint32_t base = uint32_t(scene.positions.size());
    for (const DVec3& p : {DVec3(-2, -0.6, -2), DVec3(2, -0.6, -2), DVec3(2, -0.6, 2), DVec3(-2, -0.6, 2)})
        scene.positions.push_back(p);
    scene.triangles.push_back({base, base + 2, base + 1});
    scene.triangles.push_back({base, base + 3, base + 2});
    scene.triangleMaterial.assign(scene.triangles.size(), -1);
    RenderSettings s = test::lookAtSettings(33, 33, 20.0, DVec3(0, -0.45, 3.0), DVec3(0, -0.6, 0));
    PointLight light;
    light.position = Vec3(0.0f, 3.0f, 0.0f);
    s.lights = {light};
    const EmbreeRenderer embree(scene);
    const RenderResult lit = embree.render(s);
    s.shadows = true;
    const RenderResult shadowed = embree.render(s);
    const float grey = 200.0f / 255.0f;
    EXPECT_GT(lit.image.at(16, 16).x, 0.5f);
    EXPECT_NEAR(shadowed.image.at(16, 16).x, s.ambient.x * grey, 1e-4f) << "only ambient light under the ball";
    EXPECT_GT(shadowed.image.at(1, 16).x, 0.5f) << "the floor beside the shadow stays lit";

    // The 16-wide coherent packets give the same image as single rays (odd
    // sizes leave partial packets at the edges), with and without shadows.
    for (bool shadows : {false, true}) {
        s.shadows = shadows;
        const RenderResult single = embree.render(s, EmbreeApi::Single);
        const RenderResult packet = embree.render(s, EmbreeApi::Packet16);
        EXPECT_EQ(test::countDifferentPixels(single.image, packet.image), 0u) << "shadows " << shadows;
        EXPECT_NE(packet.device.find("rtcIntersect16"), std::string::npos);
        EXPECT_NE(single.device.find("rtcIntersect1"), std::string::npos);
    }
}
