// test_supersample.cpp — anti-aliasing (render/supersample.h): the accepted
// sample counts, a supersampled frame equal to the larger frame filtered by
// hand, edges that blend, backends and the polygon baseline taking the same
// samples, and the look of voxels against the polygons they came from.
#include "test_util.h"
#include "unit/render/render_fixtures.h"

#include "vdbvox/base/error.h"
#include "vdbvox/image/compare.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/render/supersample.h"
#include "vdbvox/volume/dense_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

using namespace vdbvox;

namespace {

constexpr double kDistance = 4.0, kRadius = 0.5, kFov = 30.0;

std::unique_ptr<DenseVolume> voxelSphere(int res)
{
    auto vol = std::make_unique<DenseVolume>(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
    generateInto(*vol, *makeShape("sphere", parseShapeParams("radius=0.5")), Rgba8(200, 200, 200, 255));
    return vol;
}

RenderSettings sphereView(int size, int spp)
{
    RenderSettings s = test::lookAtSettings(size, size, kFov, DVec3(0, 0, kDistance), DVec3(0, 0, 0));
    PointLight light;
    light.position = Vec3(2.0f, 3.0f, 4.0f);
    s.lights = {light};
    s.samplesPerPixel = spp;
    return s;
}

size_t partlyCovered(const Image& image)
{
    size_t n = 0;
    for (const Vec4& p : image.pixels()) n += p.w > 0.0f && p.w < 1.0f ? 1 : 0;
    return n;
}

/// A sphere with a smaller one in front of it, one mesh.
Mesh sphereBehindSphere()
{
    Mesh scene = test::uvSphere(DVec3(0.0), kRadius, 48, 96);
    const Mesh front = test::uvSphere(DVec3(0.28, 0.2, 0.45), 0.2, 32, 64);
    const uint32_t base = uint32_t(scene.positions.size());
    scene.positions.insert(scene.positions.end(), front.positions.begin(), front.positions.end());
    scene.triangleMaterial.insert(scene.triangleMaterial.end(), front.triangleMaterial.begin(),
                                  front.triangleMaterial.end());
    for (auto t : front.triangles) {
        for (auto& i : t) i += base;
        scene.triangles.push_back(t);
    }
    return scene;
}

/// sphereBehindSphere() and its surface voxels at 96^3 with their normals
/// (and contours).
struct SphereBehindSphereVoxels {
    Mesh scene = sphereBehindSphere();
    GridPlacement grid = placeGrid(scene, 96);
    DenseVolume vol{grid.extent, grid.xform};
    std::shared_ptr<const NormalField> normals;

    SphereBehindSphereVoxels()
    {
        std::vector<NormalRecord> records;
        voxelizeSurfaceInto(vol, scene, grid, nullptr, 2, SurfaceMode::Conservative, &records);
        normals = NormalField::build(std::move(records));
    }
};

/// Pixels that `shadowed` shows darker than `lit` (the same frame without
/// shadow rays), and how many `lit` covers.
std::pair<size_t, size_t> shadowedPixels(const Image& lit, const Image& shadowed)
{
    size_t darker = 0, covered = 0;
    for (size_t i = 0; i < lit.pixels().size(); ++i) {
        const Vec4 d = lit.pixels()[i] - shadowed.pixels()[i];
        covered += lit.pixels()[i].w > 0.0f ? 1 : 0;
        darker += d.x > 2e-3f || d.y > 2e-3f || d.z > 2e-3f ? 1 : 0;
    }
    return {darker, covered};
}

double coverage(const Image& image)
{
    double sum = 0.0;
    for (const Vec4& p : image.pixels()) sum += p.w;
    return sum;
}

} // namespace

TEST(Supersample, SampleCountsAreSquares)
{
    EXPECT_EQ(supersampleFactor(1), 1);
    EXPECT_EQ(supersampleFactor(4), 2);
    EXPECT_EQ(supersampleFactor(9), 3);
    EXPECT_EQ(supersampleFactor(kMaxSamplesPerPixel), 8);
    for (int bad : {0, -4, 2, 8, 65, 81}) EXPECT_THROW(supersampleFactor(bad), UsageError) << bad;
    RenderSettings s = sphereView(40, 2);
    const auto vol = voxelSphere(32);
    EXPECT_THROW(CpuRenderer().render(vol->view(), vol->transform(), s), UsageError);
}

TEST(Supersample, AFrameIsTheLargerFrameFilteredAndEdgesBlend)
{
    const auto vol = voxelSphere(64);
    const RenderResult sharp = CpuRenderer().render(vol->view(), vol->transform(), sphereView(48, 1));
    const RenderResult smooth = CpuRenderer().render(vol->view(), vol->transform(), sphereView(48, 9));
    EXPECT_EQ(partlyCovered(sharp.image), 0u) << "one sample per pixel: a pixel is hit or not";
    EXPECT_GT(partlyCovered(smooth.image), 40u) << "nine samples: the outline's pixels are partly covered";
    EXPECT_EQ(smooth.rays, 48u * 48u * 9u);

    // The same camera at 3x the resolution, averaged 3x3 by hand.
    RenderSettings large = sphereView(48, 1);
    large.camera = Camera(144, 144, kFov);
    large.camera.lookAt(DVec3(0, 0, kDistance), DVec3(0, 0, 0));
    const RenderResult big = CpuRenderer().render(vol->view(), vol->transform(), large);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            Vec4 sum(0.0f);
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) sum += big.image.at(3 * x + i, 3 * y + j);
            ASSERT_EQ(smooth.image.at(x, y), sum * (1.0f / 9.0f)) << x << "," << y;
        }
}

TEST(Supersample, BackendsAndThePolygonBaselineTakeTheSameSamples)
{
    const auto densePtr = voxelSphere(64);
    const DenseVolume& dense = *densePtr;
    OctreeVolume octree(dense.extent(), dense.transform());
    dense.forEachActive([&](const Coord& c, Rgba8 v) { octree.setVoxel(c, v); });
    const RenderSettings s = sphereView(64, 4);
    const RenderResult a = CpuRenderer().render(dense.view(), dense.transform(), s);
    const RenderResult b = CpuRenderer().render(octree.view(), octree.transform(), s);
    EXPECT_EQ(a.image.pixels(), b.image.pixels()) << "supersampled backends stay bit-identical";

    // The polygon sphere at 16 samples covers the analytic disc to within a
    // fraction of a pixel per outline pixel; at one sample only to whole pixels.
    const Mesh sphere = test::uvSphere(DVec3(0.0), kRadius, 64, 128);
    const int size = 96;
    const double f = (size / 2.0) / std::tan(kFov / 2.0 * kPi / 180.0);
    const double disc = kPi * std::pow(f * std::tan(std::asin(kRadius / kDistance)), 2.0);
    const RenderResult polygons = EmbreeRenderer(sphere).render(sphereView(size, 16));
    EXPECT_GT(partlyCovered(polygons.image), 50u);
    EXPECT_NEAR(coverage(polygons.image), disc, 0.01 * disc);
}

// The look of voxels against the polygons they came from, both at 4 samples
// per pixel (ctest-sized: a 128^3 sphere, 160x160, one light).  Measured when
// written (issue 22): gradient normals 27.0 dB over the whole image and 23.2
// dB where both cover the pixel; face normals 19.6 / 12.7 dB; the same frame
// with its light gone 15.8 dB.  The floors sit ~2 dB under the measurements:
// room for platform rounding, none for a lost light, a wrong normal or a
// shifted sample grid.  (The targets, >= 30 dB shading, need stored
// normals.)
TEST(Supersample, VoxelsLookLikeThePolygonsTheyCameFrom)
{
    const auto vol = voxelSphere(128);
    const Mesh sphere = test::uvSphere(DVec3(0.0), kRadius, 64, 128);
    const RenderSettings s = sphereView(160, 4);
    const Image polygons = EmbreeRenderer(sphere).render(s).image;
    RenderSettings smooth = s;
    smooth.gradientNormals = true;
    const ImageDifference g =
        compareImages(CpuRenderer().render(vol->view(), vol->transform(), smooth).image, polygons);
    const ImageDifference f = compareImages(CpuRenderer().render(vol->view(), vol->transform(), s).image, polygons);
    RecordProperty("gradient_psnr_db", std::to_string(g.psnr));
    RecordProperty("gradient_shading_psnr_db", std::to_string(g.shadingPsnr));
    RecordProperty("face_psnr_db", std::to_string(f.psnr));
    EXPECT_GT(g.psnr, 25.0);
    EXPECT_GT(g.shadingPsnr, 21.0);
    EXPECT_GT(f.psnr, 17.5);
    EXPECT_LT(g.silhouetteFraction, 0.01) << "the outlines agree to within the outline's pixels";
    EXPECT_GT(g.bothCoveredFraction, 0.1);
}

// Stored normals (the implicit sphere's gradient, 16-bit octahedral), same
// frame as above.  Measured when written: 31.9 dB over the whole image,
// 31.4 dB where both cover the pixel (the shading target is 30 dB).
// Floors ~2 dB under; without the normals (face) it falls to ~13 dB.
TEST(Supersample, StoredNormalsShadeLikeThePolygons)
{
    auto vol = voxelSphere(128);
    const auto leaf = makeLeaf(makeShape("sphere", parseShapeParams("radius=0.5")), Colouring());
    ASSERT_GT(storeSceneNormals(*vol, *leaf), 1000u);
    const Mesh sphere = test::uvSphere(DVec3(0.0), kRadius, 64, 128);
    RenderSettings s = sphereView(160, 4);
    const Image polygons = EmbreeRenderer(sphere).render(s).image;
    s.storedNormals = vol->normals()->view();
    const ImageDifference d = compareImages(CpuRenderer().render(vol->view(), vol->transform(), s).image, polygons);
    RecordProperty("stored_psnr_db", std::to_string(d.psnr));
    RecordProperty("stored_shading_psnr_db", std::to_string(d.shadingPsnr));
    EXPECT_GT(d.psnr, 29.0);
    EXPECT_GT(d.shadingPsnr, 28.5);
}

// Contours against the polygons: a sphere with a smaller one in front of it
// (an occlusion edge inside the outline), voxelized from its triangles at
// 96^3 with stored normals, 160x160 at 4 samples, against Embree.  Without
// the contours the conservative voxels stand up to a voxel proud of the
// surface, so the outline and the edge where the small sphere hides the big
// one fall a voxel off the polygons'; with them rays pass those voxels.
// Measured when written: silhouette 1.07% of the pixels without, 0.03%
// with; shading 25.0 dB without, 34.9 dB with.  Floors below the measurements.
TEST(Supersample, ContoursPutOutlinesWhereThePolygonsAre)
{
    const SphereBehindSphereVoxels fixture;
    const Mesh& scene = fixture.scene;
    const DenseVolume& vol = fixture.vol;
    const auto& withContours = fixture.normals;
    ASSERT_TRUE(withContours->hasContours());
    const auto without = withContours->withoutContours();

    RenderSettings s = sphereView(160, 4);
    const Image polygons = EmbreeRenderer(scene).render(s).image;
    s.storedNormals = withContours->view();
    const ImageDifference c = compareImages(CpuRenderer().render(vol.view(), vol.transform(), s).image, polygons);
    s.storedNormals = without->view();
    const ImageDifference n = compareImages(CpuRenderer().render(vol.view(), vol.transform(), s).image, polygons);
    RecordProperty("contour_shading_psnr_db", std::to_string(c.shadingPsnr));
    RecordProperty("no_contour_shading_psnr_db", std::to_string(n.shadingPsnr));
    RecordProperty("contour_silhouette", std::to_string(c.silhouetteFraction));
    RecordProperty("no_contour_silhouette", std::to_string(n.silhouetteFraction));
    EXPECT_LT(c.silhouetteFraction, 0.5 * n.silhouetteFraction);
    EXPECT_GT(c.shadingPsnr, n.shadingPsnr + 3.0);
    EXPECT_GT(c.shadingPsnr, 32.0);
    EXPECT_GT(c.bothCoveredFraction, 0.1);
}

// A smooth normal on cubes: a shadow ray leaving the cube face meets the
// staircase of neighbouring cubes that the smooth surface does not have, and
// a convex sphere, lit from the side, shadowed its own lit half in bands
// (stored normals: 14% of its pixels in the CLI's view, 19% here; gradient
// normals 13% in the CLI's view, 21% here).  Its shadow rays start a voxel off the
// surface along the normal (render_kernel.h, SurfaceShader): measured when
// written 0.2% here with stored normals, 1.2% with the rougher gradient
// (0.4% in the CLI's view), where the light grazes.
TEST(Supersample, SmoothNormalShadowsSkipTheCubesStaircase)
{
    auto vol = voxelSphere(128);
    const auto leaf = makeLeaf(makeShape("sphere", parseShapeParams("radius=0.5")), Colouring());
    ASSERT_GT(storeSceneNormals(*vol, *leaf), 1000u);
    for (const bool stored : {true, false}) {
        RenderSettings s = sphereView(160, 1);
        if (stored) s.storedNormals = vol->normals()->view();
        s.gradientNormals = !stored;
        const Image lit = CpuRenderer().render(vol->view(), vol->transform(), s).image;
        s.shadows = true;
        const Image shadowed = CpuRenderer().render(vol->view(), vol->transform(), s).image;
        const auto [darker, covered] = shadowedPixels(lit, shadowed);
        RecordProperty(stored ? "stored_self_shadowed_fraction" : "gradient_self_shadowed_fraction",
                       std::to_string(double(darker) / double(covered)));
        ASSERT_GT(covered, 1000u);
        EXPECT_LT(double(darker), (stored ? 0.01 : 0.03) * double(covered))
            << (stored ? "stored" : "gradient") << " normals: " << darker << " of " << covered << " pixels in shadow";
    }
}

// The contours' scene (a small sphere in front of a big one), lit from the
// upper right so the small one casts a shadow on the big one: the voxels'
// shadowed frame against the polygons'.  Shadow rays of a voxel with a
// contour ignore the first voxel of their way, where the neighbours'
// conservative slabs of the same surface stand (they left single pixels in
// shadow at 512^3; at 96^3 the bias changes little here: 34.97 -> 35.05 dB,
// 758 -> 756 shadowed pixels against the polygons' 784).  Floors below.
TEST(Supersample, ContourShadowsFallWhereThePolygonsDo)
{
    const SphereBehindSphereVoxels fixture;
    const Mesh& scene = fixture.scene;
    const DenseVolume& vol = fixture.vol;
    const auto& field = fixture.normals;
    ASSERT_TRUE(field->hasContours());

    RenderSettings s = sphereView(160, 1);
    s.lights[0].position = Vec3(3.0f, 3.0f, 1.5f);
    const EmbreeRenderer embree(scene);
    const Image polygonsLit = embree.render(s).image;
    s.storedNormals = field->view();
    const Image voxelsLit = CpuRenderer().render(vol.view(), vol.transform(), s).image;
    s.shadows = true;
    const Image polygons = embree.render(s).image;
    const Image voxels = CpuRenderer().render(vol.view(), vol.transform(), s).image;
    const auto [polygonShadow, polygonCovered] = shadowedPixels(polygonsLit, polygons);
    const auto [voxelShadow, voxelCovered] = shadowedPixels(voxelsLit, voxels);
    const ImageDifference d = compareImages(voxels, polygons);
    RecordProperty("shadowed_shading_psnr_db", std::to_string(d.shadingPsnr));
    RecordProperty("polygon_shadowed_pixels", std::to_string(polygonShadow));
    RecordProperty("voxel_shadowed_pixels", std::to_string(voxelShadow));
    ASSERT_GT(polygonShadow, 200u) << "the small sphere casts a shadow on the big one";
    EXPECT_GT(double(voxelShadow), 0.8 * double(polygonShadow));
    EXPECT_LT(double(voxelShadow), 1.25 * double(polygonShadow));
    EXPECT_GT(d.shadingPsnr, 25.0);
}
