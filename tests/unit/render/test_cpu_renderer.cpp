// test_cpu_renderer.cpp — the CPU renderer against analytic expectations.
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
#include "vdbvox/base/octahedral.h"
#include "vdbvox/views/normal_view.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

using namespace vdbvox;

// A ball of radius R seen from distance D subtends asin(R/D); on the image
// plane its silhouette is a disc of radius f * tan(asin(R/D)) pixels.  The
// voxelised ball's outline deviates from the sphere by under one voxel, so the
// silhouette's effective radius sqrt(area/pi) must be within one projected
// voxel width of the analytic radius.
TEST(CpuRenderer, SphereSilhouetteAreaMatchesProjection)
{
    const int res = 128, w = 256, h = 256;
    const double R = 0.5, D = 4.0, fov = 30.0;
    DenseVolume vol = test::denseGrid(res);
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.5")), Rgba8(200, 200, 200, 255));
    RenderSettings s = test::lookAtSettings(w, h, fov, DVec3(0, 0, D), DVec3(0, 0, 0));
    const RenderResult r = CpuRenderer().render(vol.view(), vol.transform(), s);

    const double f = (w / 2.0) / std::tan(fov / 2.0 * kPi / 180.0);
    const double expectedRadius = f * std::tan(std::asin(R / D));
    const double voxelPixels = f * (2.0 / res) / (D - R);
    const double effectiveRadius = std::sqrt(double(test::coveredPixels(r.image)) / kPi);
    EXPECT_NEAR(effectiveRadius, expectedRadius, voxelPixels)
        << "area " << test::coveredPixels(r.image) << " vs " << kPi * expectedRadius * expectedRadius;
    EXPECT_EQ(r.rays, uint64_t(w * h));
    EXPECT_GT(r.totalSteps, 0u);
}

// Lambert shading with the cube-face normal: lit from the camera's side every
// visible face turns towards the light; lit from behind, none does and only
// the ambient term remains.
TEST(CpuRenderer, LambertShadingFollowsTheLight)
{
    DenseVolume vol = test::denseGrid(64);
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.6")), Rgba8(255, 255, 255, 255));
    RenderSettings s = test::lookAtSettings(64, 64, 40.0, DVec3(0, 0, 4), DVec3(0, 0, 0));
    PointLight light;
    light.position = Vec3(0.0f, 0.0f, 6.0f);
    s.lights = {light};
    const RenderResult front = CpuRenderer().render(vol.view(), vol.transform(), s);
    light.position = Vec3(0.0f, 0.0f, -6.0f);
    s.lights = {light};
    const RenderResult behind = CpuRenderer().render(vol.view(), vol.transform(), s);
    size_t covered = 0;
    for (size_t i = 0; i < front.image.pixels().size(); ++i) {
        const Vec4& f = front.image.pixels()[i];
        const Vec4& b = behind.image.pixels()[i];
        ASSERT_EQ(f.w, b.w) << "the silhouette does not depend on the light";
        if (f.w == 0.0f) continue;
        ++covered;
        EXPECT_GT(f.x, 0.5f);
        EXPECT_NEAR(b.x, s.ambient.x, 1e-6f);
    }
    EXPECT_GT(covered, 400u);
}

TEST(CpuRenderer, ShadowRaysDarkenTheFloorBehindABlocker)
{
    DenseVolume vol = test::denseGrid(64);
    generateInto(vol, *makeShape("box", parseShapeParams("center=0;-0.8;0,half_size=1;0.1;1")),
                 Rgba8(255, 255, 255, 255));
    generateInto(vol, *makeShape("box", parseShapeParams("center=0;0.4;0,half_size=0.3;0.05;0.3")),
                 Rgba8(255, 0, 0, 255));
    // Camera low on +Z, under the blocker's edge, looking at the floor below it.
    RenderSettings s = test::lookAtSettings(33, 33, 20.0, DVec3(0, -0.45, 3.0), DVec3(0, -0.7, 0));
    PointLight light;
    light.position = Vec3(0.0f, 3.0f, 0.0f);
    s.lights = {light};
    const RenderResult lit = CpuRenderer().render(vol.view(), vol.transform(), s);
    s.shadows = true;
    const RenderResult shadowed = CpuRenderer().render(vol.view(), vol.transform(), s);
    const float centreLit = lit.image.at(16, 16).x, centreShadow = shadowed.image.at(16, 16).x;
    EXPECT_GT(centreLit, 0.5f);
    EXPECT_NEAR(centreShadow, s.ambient.x, 1e-5f) << "only ambient light under the blocker";
    EXPECT_GT(shadowed.totalSteps, lit.totalSteps) << "shadow rays are counted as traversal steps";
}

// Front-to-back compositing through a slab n voxels thick of per-voxel alpha a
// leaves transmittance (1 - a)^n.
TEST(CpuRenderer, AccumulateThroughASlabMatchesTransmittance)
{
    const int res = 32;
    DenseVolume vol(CoordBBox::fromDim(res, res, res), Transform(1.0, DVec3(0.0)));
    const int thickness = 4;
    const uint8_t alpha = 64;
    for (int x = 0; x < res; ++x)
        for (int y = 0; y < res; ++y)
            for (int z = 10; z < 10 + thickness; ++z) vol.setVoxel(Coord(x, y, z), Rgba8(255, 128, 0, alpha));
    RenderSettings s = test::lookAtSettings(9, 9, 10.0, DVec3(16, 16, 40), DVec3(16, 16, 0));
    s.mode = RenderMode::Accumulate;
    s.opacityThreshold = 1.0f;
    const RenderResult r = CpuRenderer().render(vol.view(), vol.transform(), s);
    const double a = alpha / 255.0;
    const double transmittance = std::pow(1.0 - a, thickness);
    const Vec4 p = r.image.at(4, 4);
    EXPECT_NEAR(p.w, 1.0 - transmittance, 1e-4);
    EXPECT_NEAR(p.x, 1.0 - transmittance, 1e-4); // red 1.0 accumulates like alpha
    EXPECT_NEAR(p.y, (128.0 / 255.0) * (1.0 - transmittance), 1e-4);
}

TEST(CpuRenderer, EmptyVolumeRendersBackground)
{
    DenseVolume vol = test::denseGrid(16);
    RenderSettings s = test::lookAtSettings(8, 8, 60.0, DVec3(0, 0, 3), DVec3(0, 0, 0));
    s.background = Vec4(0.2f, 0.3f, 0.4f, 1.0f);
    const RenderResult r = CpuRenderer().render(vol.view(), vol.transform(), s);
    for (const Vec4& p : r.image.pixels()) EXPECT_EQ(p, s.background);
    EXPECT_EQ(r.totalSteps, 0u);
}

TEST(CpuRenderer, TooManyLightsRefused)
{
    DenseVolume vol = test::denseGrid(8);
    RenderSettings s = test::lookAtSettings(8, 8, 60.0, DVec3(0, 0, 3), DVec3(0, 0, 0));
    s.lights.resize(size_t(kMaxLights) + 1);
    EXPECT_THROW(CpuRenderer().render(vol.view(), vol.transform(), s), Error);
}

TEST(CpuRenderer, ThreadCountDoesNotChangeTheImage)
{
    DenseVolume vol = test::denseGrid(48);
    generateInto(vol, *makeShape("torus", {}), Rgba8(100, 200, 50, 255));
    RenderSettings s = test::lookAtSettings(64, 48, 50.0, DVec3(1.5, 1.2, 2.0), DVec3(0, 0, 0));
    s.shadows = true;
    s.lights = {autoLight(vol.worldBounds(), s.camera)};
    s.threads = 1;
    const RenderResult one = CpuRenderer().render(vol.view(), vol.transform(), s);
    s.threads = 2;
    s.tileSize = 7;
    const RenderResult two = CpuRenderer().render(vol.view(), vol.transform(), s);
    EXPECT_EQ(one.image.pixels(), two.image.pixels());
    EXPECT_EQ(one.totalSteps, two.totalSteps);
}

TEST(CpuRenderer, HeatmapShowsWhereRaysWork)
{
    DenseVolume vol = test::denseGrid(32);
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.5")), Rgba8(255, 255, 255, 255));
    RenderSettings s = test::lookAtSettings(48, 48, 30.0, DVec3(0, 0, 4), DVec3(0, 0, 0));
    s.keepStepImage = true;
    const RenderResult r = CpuRenderer().render(vol.view(), vol.transform(), s);
    ASSERT_EQ(r.steps.size(), size_t(48 * 48));
    const Image heat = stepHeatmap(r);
    EXPECT_EQ(heat.at(0, 0), Vec4(0, 0, 0, 1)) << "a ray that misses the volume costs nothing: black";
    EXPECT_GT(r.steps[24 * 48 + 24], 0u);
    EXPECT_GT(heat.at(24, 24).x + heat.at(24, 24).y + heat.at(24, 24).z, 0.0f);
    uint32_t maxSteps = 0;
    for (uint32_t v : r.steps) maxSteps = std::max(maxSteps, v);
    EXPECT_EQ(maxSteps, r.maxSteps);
    s.keepStepImage = false;
    EXPECT_THROW(stepHeatmap(CpuRenderer().render(vol.view(), vol.transform(), s)), Error);
}

TEST(CpuRenderer, OrthographicSilhouetteHasNoPerspective)
{
    const int res = 128, w = 200, h = 200;
    DenseVolume vol = test::denseGrid(res);
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.5")), Rgba8(200, 200, 200, 255));
    RenderSettings s = test::lookAtSettings(w, h, 30.0, DVec3(0, 0, 4), DVec3(0, 0, 0));
    s.camera.setOrthographic(2.0); // 2 world units across 200 pixels
    const RenderResult r = CpuRenderer().render(vol.view(), vol.transform(), s);
    const double pixelsPerUnit = w / 2.0, voxelPixels = pixelsPerUnit * 2.0 / res;
    EXPECT_NEAR(std::sqrt(double(test::coveredPixels(r.image)) / kPi), 0.5 * pixelsPerUnit, voxelPixels);
    // Parallel rays: moving the camera back changes nothing.
    RenderSettings far = s;
    far.camera.lookAt(DVec3(0, 0, 9), DVec3(0, 0, 0));
    far.camera.setOrthographic(2.0);
    EXPECT_EQ(test::coveredPixels(CpuRenderer().render(vol.view(), vol.transform(), far).image),
              test::coveredPixels(r.image));
}

// A solid ball lit from the camera: gradient normals shade it closer to the
// analytic sphere than the cube-face normal does.
TEST(CpuRenderer, GradientNormalsApproachTheTrueSphere)
{
    DenseVolume vol = test::denseGrid(96);
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.6")), Rgba8(255, 255, 255, 255));
    RenderSettings s = test::lookAtSettings(96, 96, 30.0, DVec3(0, 0, 4), DVec3(0, 0, 0));
    s.ambient = Vec3(0.0f);
    PointLight light;
    light.position = Vec3(0.0f, 0.0f, 40.0f);
    s.lights = {light};
    const RenderResult face = CpuRenderer().render(vol.view(), vol.transform(), s);
    s.gradientNormals = true;
    const RenderResult smooth = CpuRenderer().render(vol.view(), vol.transform(), s);
    double errFace = 0.0, errSmooth = 0.0;
    size_t n = 0;
    const RayGenerator gen = s.camera.rayGenerator();
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
            if (face.image.at(x, y).w == 0.0f) continue;
            const Ray ray = gen.ray(x, y);
            // Analytic hit on the sphere of radius 0.6.
            const float b = glm::dot(ray.origin, ray.dir), c = glm::dot(ray.origin, ray.origin) - 0.36f;
            const float disc = b * b - c;
            if (disc <= 0.0f) continue;
            const Vec3 p = ray.at(-b - std::sqrt(disc));
            const float expected = std::max(0.0f, glm::dot(glm::normalize(p), glm::normalize(light.position - p)));
            errFace += std::abs(face.image.at(x, y).x - expected);
            errSmooth += std::abs(smooth.image.at(x, y).x - expected);
            ++n;
        }
    ASSERT_GT(n, 1000u);
    EXPECT_LT(errSmooth, 0.7 * errFace) << "mean error face " << errFace / n << " gradient " << errSmooth / n;
}

TEST(CpuRenderer, MaximumIntensityPicksTheBrightVoxel)
{
    DenseVolume vol(CoordBBox::fromDim(16, 16, 16), Transform(1.0, DVec3(0.0)));
    for (int z = 0; z < 16; ++z) vol.setVoxel(Coord(8, 8, z), Rgba8(40, 40, 40, 255));
    vol.setVoxel(Coord(8, 8, 3), Rgba8(250, 10, 10, 255)); // bright, behind dim voxels
    RenderSettings s = test::lookAtSettings(9, 9, 5.0, DVec3(8.5, 8.5, 40), DVec3(8.5, 8.5, 0));
    s.mode = RenderMode::Max;
    const Vec4 p = CpuRenderer().render(vol.view(), vol.transform(), s).image.at(4, 4);
    EXPECT_NEAR(p.x, 250.0f / 255.0f, 1e-6f);
    EXPECT_NEAR(p.y, 10.0f / 255.0f, 1e-6f);
    EXPECT_EQ(p.w, 1.0f);
    // A thin fog: the densest sample shows at its own opacity over the
    // background, so MIP shows how dense the fog is, not a flat silhouette.
    DenseVolume fog(CoordBBox::fromDim(16, 16, 16), Transform(1.0, DVec3(0.0)));
    for (int z = 0; z < 16; ++z) fog.setVoxel(Coord(8, 8, z), Rgba8(200, 200, 200, uint8_t(10 + z)));
    s.background = Vec4(0.0f, 0.0f, 0.0f, 0.0f);
    const Vec4 q = CpuRenderer().render(fog.view(), fog.transform(), s).image.at(4, 4);
    const float a = 25.0f / 255.0f; // z = 15, the densest
    EXPECT_NEAR(q.w, a, 1e-6f);
    EXPECT_NEAR(q.x, a * 200.0f / 255.0f, 1e-6f);
}

// Average (X-ray): the path-length-weighted mean over the volume's bounds;
// a uniform block filling the bounds averages to its own colour and alpha.
TEST(CpuRenderer, AverageOfAUniformBlockIsItsColour)
{
    DenseVolume vol(CoordBBox::fromDim(8, 8, 8), Transform(1.0, DVec3(0.0)));
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) vol.setVoxel(Coord(x, y, z), Rgba8(255, 102, 0, 128));
    RenderSettings s = test::lookAtSettings(9, 9, 5.0, DVec3(4, 4, 30), DVec3(4, 4, 0));
    s.mode = RenderMode::Average;
    const Vec4 p = CpuRenderer().render(vol.view(), vol.transform(), s).image.at(4, 4);
    const float a = 128.0f / 255.0f;
    EXPECT_NEAR(p.w, a, 1e-4f);
    EXPECT_NEAR(p.x, a * 1.0f, 1e-4f);
    EXPECT_NEAR(p.y, a * 0.4f, 1e-4f);
}

// Accumulate with shadows: an opaque white layer facing the camera is lit by a
// light behind it through a slab 4 voxels thick of per-voxel alpha a (which the
// camera never sees): the pixel is the slab's transmittance (1 - a)^4.
TEST(CpuRenderer, AccumulateShadowsUseTransmittance)
{
    DenseVolume vol(CoordBBox::fromDim(32, 32, 32), Transform(1.0, DVec3(0.0)));
    for (int x = 0; x < 32; ++x)
        for (int y = 0; y < 32; ++y) {
            vol.setVoxel(Coord(x, y, 10), Rgba8(255, 255, 255, 255));
            for (int z = 2; z < 6; ++z) vol.setVoxel(Coord(x, y, z), Rgba8(0, 0, 0, 64));
        }
    RenderSettings s = test::lookAtSettings(9, 9, 2.0, DVec3(16.5, 16.5, 40), DVec3(16.5, 16.5, 0));
    s.mode = RenderMode::Accumulate;
    s.shadows = true;
    s.ambient = Vec3(0.0f);
    PointLight light;
    light.position = Vec3(16.5f, 16.5f, -30.0f);
    s.lights = {light};
    const Vec4 p = CpuRenderer().render(vol.view(), vol.transform(), s).image.at(4, 4);
    const double expected = std::pow(1.0 - 64.0 / 255.0, 4);
    EXPECT_NEAR(p.x, expected, 2e-3);
    EXPECT_NEAR(p.w, 1.0, 1e-6);
    // Without the slab the layer is fully lit.
    for (int x = 0; x < 32; ++x)
        for (int y = 0; y < 32; ++y)
            for (int z = 2; z < 6; ++z) vol.setVoxel(Coord(x, y, z), Rgba8());
    EXPECT_NEAR(CpuRenderer().render(vol.view(), vol.transform(), s).image.at(4, 4).x, 1.0, 1e-4);
}

// Accumulate with shadows memoizes each voxel's transmittance for the frame:
// the image is the one every sample's own shadow rays give (no acceleration:
// no memo), bit for bit, with a fraction of the traversal steps.
TEST(CpuRenderer, TransmittanceMemoKeepsTheImageAndSavesShadowRays)
{
    DenseVolume vol(CoordBBox::fromDim(40, 40, 40), Transform(0.05, DVec3(-1.0)));
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.8")), Rgba8(230, 230, 230, 40));
    generateInto(vol, *makeShape("sphere", parseShapeParams("center=0.3;0.3;0,radius=0.3")), Rgba8(250, 120, 60, 160));
    RenderSettings s = test::lookAtSettings(160, 120, 40.0, DVec3(0.5, 0.8, 3.5), DVec3(0, 0, 0));
    s.mode = RenderMode::Accumulate;
    s.shadows = true;
    PointLight a, b;
    a.position = Vec3(2.0f, 3.0f, 1.0f);
    b.position = Vec3(-2.5f, 0.5f, -1.0f);
    b.colour = Vec3(0.4f, 0.5f, 1.0f);
    s.lights = {a, b};
    const RenderResult memo = CpuRenderer().render(vol.view(), vol.transform(), s);
    s.acceleration = false;
    const RenderResult plain = CpuRenderer().render(vol.view(), vol.transform(), s);
    EXPECT_GT(memo.transmittanceCacheBytes, 0u);
    EXPECT_EQ(plain.transmittanceCacheBytes, 0u);
    std::string first;
    EXPECT_EQ(test::countDifferentPixels(memo.image, plain.image, &first), 0u) << first;
    EXPECT_LT(memo.totalSteps * 4, plain.totalSteps) << "each voxel's shadow rays once, not once per sample";
}

// --shadow-block 2 and 4 light each 2^3 / 4^3 block from its centre: 8x / 64x
// fewer shadow rays, and an error against the exact light that this bounds.
// Measured when written on this deliberately hard scene (a coarse 48^3 fog
// with a dense slab casting a sharp shadow, each voxel ~2 pixels wide), in
// linear colour: block 2 mean 0.0124, 99th percentile of covered pixels
// 0.152; block 4: 0.0323, 0.282.  On cortex_smoke.vdb at 800x600 block 2
// gave mean 0.0009, 99th percentile 0.060.  Block 1 is the exact image.
TEST(CpuRenderer, ShadowBlocksBoundTheirErrorAgainstExactLight)
{
    DenseVolume vol(CoordBBox::fromDim(48, 48, 48), Transform(2.0 / 48, DVec3(-1.0)));
    generateInto(vol, *makeShape("sphere", parseShapeParams("radius=0.85")), Rgba8(230, 230, 230, 30));
    generateInto(vol, *makeShape("box", parseShapeParams("center=0.2;0.45;0.1,half_size=0.25;0.08;0.3")),
                 Rgba8(200, 200, 200, 220));
    RenderSettings s = test::lookAtSettings(96, 72, 40.0, DVec3(0.4, 0.6, 3.6), DVec3(0, 0, 0));
    s.mode = RenderMode::Accumulate;
    s.shadows = true;
    PointLight light;
    light.position = Vec3(0.8f, 3.0f, 0.6f);
    s.lights = {light};
    const RenderResult exact = CpuRenderer().render(vol.view(), vol.transform(), s);
    for (const auto& [block, meanBound, tailBound] : {std::tuple{2, 0.018, 0.2}, std::tuple{4, 0.045, 0.36}}) {
        s.shadowBlock = block;
        const RenderResult coarse = CpuRenderer().render(vol.view(), vol.transform(), s);
        std::vector<double> errors;
        double sum = 0.0;
        for (size_t i = 0; i < exact.image.pixels().size(); ++i) {
            const Vec4 &a = exact.image.pixels()[i], &b = coarse.image.pixels()[i];
            const double e = std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z)});
            sum += e;
            if (a.w > 0.0f) errors.push_back(e);
        }
        ASSERT_FALSE(errors.empty());
        std::sort(errors.begin(), errors.end());
        const double mean = sum / double(exact.image.pixels().size());
        const double tail = errors[errors.size() * 99 / 100];
        RecordProperty("block" + std::to_string(block) + "_mean", std::to_string(mean));
        RecordProperty("block" + std::to_string(block) + "_p99", std::to_string(tail));
        EXPECT_GT(mean, 0.0) << "a coarser light changes something";
        EXPECT_LT(mean, meanBound) << "block " << block;
        EXPECT_LT(tail, tailBound) << "block " << block;
        EXPECT_LT(coarse.totalSteps, exact.totalSteps);
    }
    s.shadowBlock = 3;
    EXPECT_THROW(CpuRenderer().render(vol.view(), vol.transform(), s), Error);
}

// Tiles whose rays all miss the bounds are filled without tracing; the image
// and the per-pixel steps must be what tracing every pixel gives, whichever
// way the camera looks (volume in a corner, at an edge, behind, around it).
TEST(CpuRenderer, CulledTilesMatchTracingEveryPixel)
{
    DenseVolume vol = test::denseGrid(48);
    generateInto(vol, *makeShape("torus", {}), Rgba8(200, 90, 30, 255));
    const VolumeView view = vol.view();
    const std::vector<std::pair<DVec3, DVec3>> cameras = {
        {{3.0, 2.0, 3.0}, {2.0, 1.6, 1.0}}, {{0.0, 0.0, 4.0}, {0.0, 0.0, 0.0}},   {{0.0, 0.0, 4.0}, {0.0, 0.0, 8.0}},
        {{0.5, 0.2, 0.3}, {3.0, 0.0, 0.3}}, {{-2.0, 0.1, 1.0}, {0.0, 1.4, -0.2}}, {{1.3, 1.3, 1.3}, {5.0, 5.0, 5.0}},
    };
    size_t background = 0, covered = 0;
    for (const auto& [eye, target] : cameras) {
        RenderSettings s = test::lookAtSettings(97, 61, 60.0, eye, target);
        s.background = Vec4(0.1f, 0.2f, 0.3f, 0.5f);
        s.tileSize = 8;
        s.keepStepImage = true;
        s.acceleration = false;
        const RenderResult r = CpuRenderer().render(vol.view(), vol.transform(), s);
        const FrameParams fp = makeFrameParams(s, vol.transform());
        for (int y = 0; y < fp.height; ++y)
            for (int x = 0; x < fp.width; ++x) {
                const PixelResult p = std::visit([&](const auto& v) { return shadePixel(v, fp, x, y); }, view);
                ASSERT_EQ(r.image.at(x, y), p.colour) << "pixel " << x << "," << y << " eye " << eye.x << "," << eye.y;
                ASSERT_EQ(r.steps[size_t(y) * fp.width + x], p.steps) << "pixel " << x << "," << y;
                background += p.steps == 0;
                covered += p.colour.w == 1.0f;
            }
    }
    EXPECT_GT(background, 97u * 61u);
    EXPECT_GT(covered, 500u);
}

// Where a hit's shadow ray starts (detail::SurfaceShader): just off the
// entered cube face with face normals; with a smooth normal on cubes, a voxel
// further along the ray where the voxel has a contour (past the neighbours'
// slabs of the same surface), a voxel off the surface along the normal where
// it has a normal alone (clear of the staircase the smooth surface lacks).
TEST(CpuRenderer, SmoothShadedShadowRaysStartAVoxelOffTheCubes)
{
    DenseVolume vol(CoordBBox::fromDim(8, 8, 8), Transform(1.0, DVec3(0.0)));
    vol.setVoxel(Coord(4, 4, 4), Rgba8(200, 200, 200, 255));
    FrameParams fp;
    fp.shadows = true;
    fp.lightCount = 1;
    fp.lights[0].position = Vec3(4.5f, 20.0f, 30.0f);
    Ray ray;
    ray.origin = Vec3(4.5f, 4.25f, 20.0f);
    ray.dir = Vec3(0.0f, 0.0f, -1.0f);
    ray.tmax = 100.0f;
    Span s;
    s.voxel = Coord(4, 4, 4);
    s.enteredAxis = 2;
    s.t0 = 15.0f; // through the z = 5 face
    s.t1 = 16.0f;
    s.value = Rgba8(200, 200, 200, 255);
    const Vec3 p = ray.at(15.0f), light = fp.lights[0].position;
    const VolumeView view = vol.view();
    using detail::kShadowBiasVoxels;
    const uint16_t code = encodeOctahedral(glm::normalize(Vec3(0.0f, 1.0f, 1.0f)));
    const Vec3 n = decodeOctahedral(code);
    auto shadowRay = [&](const uint32_t* entry) {
        detail::SurfaceShader shader(std::get<DenseView>(view), fp, ray, s, entry);
        Ray r;
        EXPECT_TRUE(shader.nextShadowRay(fp, r)) << "the surface faces the light";
        return r;
    };
    auto expectNear = [](const Vec3& a, const Vec3& b, const char* what) {
        EXPECT_LT(glm::length(a - b), 1e-5f)
            << what << ": " << a.x << "," << a.y << "," << a.z << " against " << b.x << "," << b.y << "," << b.z;
    };
    const Vec3 offFace = p + Vec3(0.0f, 0.0f, 1e-3f);

    const Ray face = shadowRay(nullptr);
    expectNear(face.origin, offFace, "face normal");
    EXPECT_NEAR(face.tmax, glm::length(light - p), 1e-4f);

    const uint32_t normalOnly = uint32_t(code) | (uint32_t(kNoContour) << 16);
    const Ray offNormal = shadowRay(&normalOnly);
    expectNear(offNormal.origin, p + n * kShadowBiasVoxels, "normal alone");
    expectNear(offNormal.dir, glm::normalize(light - offNormal.origin), "normal alone, direction");
    EXPECT_NEAR(offNormal.tmax, glm::length(light - offNormal.origin), 1e-4f);

    const uint32_t withContour = uint32_t(code) | (uint32_t(encodeContour(-0.2, 0.1)) << 16);
    const Ray pastVoxel = shadowRay(&withContour);
    const Vec3 toLight = glm::normalize(light - p);
    expectNear(pastVoxel.origin, offFace + toLight * kShadowBiasVoxels, "contour");
    expectNear(pastVoxel.dir, toLight, "contour, direction");
    EXPECT_NEAR(pastVoxel.tmax, glm::length(light - p) - kShadowBiasVoxels, 1e-4f);
}
