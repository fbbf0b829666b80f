// test_skip_grid.cpp — the empty-space skip grid: its distances, its
// occupancy, and that rays started from it give the images they gave before.
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"

#include "vdbvox/base/error.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/render/accel/frame_acceleration.h"
#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/render/render_kernel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <random>

using namespace vdbvox;
using vdbvox::test::AcceleratedOctree;
using vdbvox::test::makeVolume;
using vdbvox::test::mixedOctree;

namespace {

uint8_t bruteChebyshev(const std::vector<uint8_t>& occ, const int32_t d[3], int x, int y, int z)
{
    int best = 255;
    for (int k = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j)
            for (int i = 0; i < d[0]; ++i)
                if (occ[(size_t(k) * d[1] + j) * d[0] + i])
                    best = std::min(best, std::max({std::abs(i - x), std::abs(j - y), std::abs(k - z)}));
    return uint8_t(best);
}

} // namespace

TEST(SkipGrid, DistanceTransformIsTheExactChebyshevDistance)
{
    std::mt19937 rng(7);
    for (const auto& dims :
         std::vector<std::array<int32_t, 3>>{{1, 1, 1}, {9, 1, 1}, {7, 5, 1}, {13, 11, 9}, {6, 17, 4}}) {
        for (double fill : {0.0, 0.002, 0.02, 0.3}) {
            const int32_t d[3] = {dims[0], dims[1], dims[2]};
            const size_t cubes = size_t(d[0]) * size_t(d[1]) * size_t(d[2]);
            std::vector<uint8_t> occ(cubes);
            std::bernoulli_distribution coin(fill);
            for (uint8_t& o : occ) o = coin(rng) ? 1 : 0;
            std::vector<uint8_t> dist = occ;
            chebyshevDistanceTransform(dist, d);
            for (int z = 0; z < d[2]; ++z)
                for (int y = 0; y < d[1]; ++y)
                    for (int x = 0; x < d[0]; ++x)
                        ASSERT_EQ(int(dist[(size_t(z) * d[1] + y) * d[0] + x]), int(bruteChebyshev(occ, d, x, y, z)))
                            << dims[0] << "x" << dims[1] << "x" << dims[2] << " fill " << fill << " at " << x << ","
                            << y << "," << z;
        }
    }
    const int32_t bad[3] = {2, 2, 2};
    std::vector<uint8_t> wrongSize(7);
    EXPECT_THROW(chebyshevDistanceTransform(wrongSize, bad), Error);
}

// Every cube that holds a voxel must read 0 (the grid may be conservative,
// never the other way), for both hierarchical views; the dense view gets none.
TEST(SkipGrid, EveryCubeHoldingAVoxelIsMarked)
{
    for (const std::string backend : {"octree", "vdb"}) {
        auto v = makeVolume(backend, 96);
        std::mt19937 rng(11);
        std::uniform_int_distribution<int> pos(0, 95);
        for (int i = 0; i < 300; ++i) v->setVoxel(Coord(pos(rng), pos(rng), pos(rng)), Rgba8(200, 10, 10, 255));
        generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.3;0.2;-0.1,radius=0.3")), Rgba8(9, 9, 9, 255));
        const SkipGrid g = buildSkipGrid(v->view());
        ASSERT_TRUE(g.enabled()) << backend;
        const SkipGridView gv = g.view();
        size_t zeros = 0, far = 0;
        v->forEachActive([&](const Coord& c, Rgba8) {
            int32_t idx[3];
            for (int a = 0; a < 3; ++a) {
                idx[a] = (c[a] - gv.origin[a]) >> gv.log2Cell;
                ASSERT_GE(idx[a], 1) << backend; // the margin cube is empty
                ASSERT_LT(idx[a], gv.dims[a] - 1) << backend;
            }
            EXPECT_EQ(gv.distance[(size_t(idx[2]) * gv.dims[1] + idx[1]) * gv.dims[0] + idx[0]], 0) << backend;
        });
        for (uint8_t d : g.distances()) {
            zeros += d == 0;
            far += d >= 2;
        }
        EXPECT_GT(far, 0u) << backend << ": a sparse volume must leave cubes to jump";
        EXPECT_LT(zeros, g.distances().size()) << backend;
    }
    auto dense = makeVolume("dense", 16);
    dense->setVoxel(Coord(3, 3, 3), Rgba8(1, 2, 3, 255));
    EXPECT_FALSE(buildSkipGrid(dense->view()).enabled());
    auto empty = makeVolume("octree", 16);
    EXPECT_FALSE(buildSkipGrid(empty->view()).enabled());
}

// The grid moves where rays start and nothing else: every mode, with shadows,
// from outside, far away, grazing and inside the bounds, gives the same image
// with and without it, and the jumps make the march cheaper.
TEST(SkipGrid, RendersAreIdenticalWithAndWithoutIt)
{
    for (const std::string backend : {"octree", "vdb"}) {
        auto v = makeVolume(backend, 128);
        generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 200));
        generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.6;0.6;0.6,radius=0.2")),
                     Rgba8(40, 200, 90, 90));
        generateInto(*v, *makeShape("box", parseShapeParams("center=-0.8;-0.5;-0.75,half_size=0.1;0.4;0.15")),
                     Rgba8(250, 250, 250, 255));
        struct Case {
            RenderMode mode;
            bool shadows;
            DVec3 eye;
            bool orthographic = false; // rays start from tile beams, not the start-depth map
        };
        const std::vector<Case> cases = {
            {RenderMode::First, false, {1.4, 1.1, 2.2}},
            {RenderMode::First, true, {-2.5, 0.4, 1.0}},
            {RenderMode::First, false, {30.0, 12.0, -40.0}},
            {RenderMode::First, false, {0.05, 0.02, 0.0}},
            {RenderMode::First, false, {3.0, 0.0, 0.001}},
            {RenderMode::Accumulate, false, {1.4, -1.1, 2.2}},
            {RenderMode::Accumulate, true, {1.0, 2.0, -2.0}},
            {RenderMode::Average, false, {2.0, 1.0, 2.0}},
            {RenderMode::Max, false, {-1.5, -1.5, 2.0}},
            {RenderMode::First, true, {1.4, 1.1, 2.2}, true},
            {RenderMode::Accumulate, false, {-2.0, 0.5, 1.5}, true},
        };
        for (const Case& c : cases) {
            RenderSettings s;
            s.camera = Camera(96, 72, 50.0);
            s.camera.lookAt(c.eye, DVec3(0.1, -0.05, 0.0));
            if (c.orthographic) s.camera.setOrthographic(2.2);
            s.mode = c.mode;
            s.shadows = c.shadows;
            s.lights = {autoLight(v->worldBounds(), s.camera)};
            s.threads = 2;
            s.acceleration = true;
            const RenderResult with = CpuRenderer().render(v->view(), v->transform(), s);
            s.acceleration = false;
            const RenderResult without = CpuRenderer().render(v->view(), v->transform(), s);
            EXPECT_GT(with.skipGridBytes, 0u);
            if (backend == "octree") {
                EXPECT_GT(with.brickBytes, 0u);
            }
            EXPECT_EQ(without.skipGridBytes + without.brickBytes, 0u);
            std::string first;
            EXPECT_EQ(test::countDifferentPixels(with.image, without.image, &first), 0u)
                << backend << " mode " << renderModeName(c.mode) << " eye " << c.eye.x << "," << c.eye.y << ","
                << c.eye.z << ": " << first;
        }
    }
}

// The NanoVDB view's wide nodes leave many 8-voxel empty steps near surfaces;
// the grid must take most of them (the measured reason it exists).
TEST(SkipGrid, JumpsCutTheStepsOfTheVdbView)
{
    auto v = makeVolume("vdb", 256);
    // Two balls at opposite corners: the bounds between them are empty.
    generateInto(*v, *makeShape("sphere", parseShapeParams("center=-0.7;-0.7;-0.7,radius=0.2")),
                 Rgba8(200, 200, 200, 255));
    generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.7;0.7;0.7,radius=0.2")),
                 Rgba8(200, 200, 200, 255));
    RenderSettings s;
    s.camera = Camera(64, 64, 40.0);
    s.camera.lookAt(DVec3(-0.5, 3.0, 0.4), DVec3(0, 0, 0));
    s.threads = 1;
    const RenderResult with = CpuRenderer().render(v->view(), v->transform(), s);
    s.acceleration = false;
    const RenderResult without = CpuRenderer().render(v->view(), v->transform(), s);
    EXPECT_EQ(test::countDifferentPixels(with.image, without.image), 0u);
    EXPECT_LT(double(with.totalSteps), 0.8 * double(without.totalSteps))
        << with.totalSteps << " steps with the grid, " << without.totalSteps << " without";
}

// A real model, where voxels sit on the faces of the bounds: a ray that makes
// no jump must keep its own start (the clip's entry can equal a voxel's entry,
// and shading would then take the ray to begin inside the voxel).
TEST(SkipGrid, BunnyRendersTheSameOnEveryView)
{
    const std::string path = test::sharedData("meshes/stanford/bunny/bun_zipper.ply");
    if (path.empty()) GTEST_SKIP() << "../shared/data/meshes/stanford/bunny/bun_zipper.ply is not present";
    const Mesh mesh = loadMesh(path);
    const GridPlacement grid = placeGrid(mesh, 256);
    const VoxelRecords voxels = voxelizeSurface(mesh, grid, nullptr, 2);
    for (const std::string backend : {"octree", "vdb"}) {
        auto v = BackendRegistry::global().require(backend).create(grid.extent, grid.xform);
        v->insertBatch(voxels.data(), voxels.size());
        const WorldBox box = v->worldBounds();
        const DVec3 lo = box.lo, hi = box.hi;
        const DVec3 centre = 0.5 * (lo + hi);
        for (int view = 0; view < 2; ++view) {
            RenderSettings s;
            s.camera = autoFrameCamera(v->worldBounds(), 480, 270);
            // The second view from below and behind, with shadow rays.
            if (view == 1) s.camera.lookAt(centre + 1.6 * glm::length(hi - lo) * DVec3(-0.5, -0.4, -0.77), centre);
            s.lights = {autoLight(v->worldBounds(), s.camera)};
            s.shadows = view == 1;
            s.threads = 2;
            const RenderResult with = CpuRenderer().render(v->view(), v->transform(), s);
            s.acceleration = false;
            const RenderResult without = CpuRenderer().render(v->view(), v->transform(), s);
            std::string first;
            EXPECT_EQ(test::countDifferentPixels(with.image, without.image, &first), 0u)
                << backend << " view " << view << ": " << first;
        }
    }
}

// At a coarse level of detail the octree renders whole nodes as cells: the
// skip grid must count them as occupied (a node of 16^3 covers 8 cubes).
TEST(SkipGrid, LevelOfDetailRendersAreIdentical)
{
    auto v = makeVolume("octree", 128);
    generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
    const auto& tree = dynamic_cast<const OctreeVolume&>(*v);
    for (int lod : {1, 3, 4, 6}) {
        RenderSettings s;
        s.camera = Camera(96, 72, 50.0);
        s.camera.lookAt(DVec3(1.6, 1.2, 2.0), DVec3(0.1, -0.05, 0.0));
        s.lights = {autoLight(v->worldBounds(), s.camera)};
        s.shadows = true;
        s.threads = 2;
        const VolumeView view = tree.octreeView(lod);
        const RenderResult with = CpuRenderer().render(view, v->transform(), s);
        s.acceleration = false;
        const RenderResult without = CpuRenderer().render(view, v->transform(), s);
        EXPECT_GT(with.skipGridBytes, 0u);
        std::string first;
        EXPECT_EQ(test::countDifferentPixels(with.image, without.image, &first), 0u) << "lod " << lod << ": " << first;
    }
}

// The tile's beam may only start rays where nothing lies before: for every
// pixel of every tile, the first voxel its ray meets (plain walk) begins after
// the tile's start, for perspective and orthographic cameras.  And it must do
// its work: most of the way to the surface is skipped.
TEST(SkipGrid, TileBeamsStartBeforeEveryRaysFirstVoxel)
{
    constexpr int res = 128;
    auto v = mixedOctree(res);
    const VolumeView view = v->view();
    const SkipGrid grid = buildSkipGrid(view);
    ASSERT_TRUE(grid.enabled());
    const OctreeView& octree = std::get<OctreeView>(view);
    for (int camera = 0; camera < 3; ++camera) {
        RenderSettings s;
        s.camera = Camera(160, 120, camera == 1 ? 80.0 : 40.0);
        s.camera.lookAt(camera == 2 ? DVec3(0.3, 2.5, -2.0) : DVec3(2.2, 1.4, 2.8), DVec3(0.1, 0.0, -0.1));
        if (camera == 2) s.camera.setOrthographic(2.5);
        FrameParams fp = makeFrameParams(s, v->transform());
        fp.skip = grid.view();
        double skipped = 0.0, toSurface = 0.0;
        for (int tile : {16, 5}) {
            for (int y0 = 0; y0 < fp.height; y0 += tile)
                for (int x0 = 0; x0 < fp.width; x0 += tile) {
                    const int x1 = std::min(fp.width, x0 + tile), y1 = std::min(fp.height, y0 + tile);
                    uint32_t steps = 0;
                    const float start = detail::tileMarchStart(octree, fp, x0, y0, x1, y1, steps);
                    float nearest = FLT_MAX;
                    for (int y = y0; y < y1; ++y)
                        for (int x = x0; x < x1; ++x) {
                            const Ray ray = fp.rays.ray(x, y);
                            detail::FirstHitVisitor hit;
                            octree.march(ray, hit);
                            if (!hit.hit) continue;
                            const float inf =
                                std::max({std::fabs(ray.dir.x), std::fabs(ray.dir.y), std::fabs(ray.dir.z)});
                            ASSERT_LE(start, hit.span.t0 - 0.5f / inf)
                                << "camera " << camera << " tile " << tile << " pixel " << x << "," << y;
                            nearest = std::min(nearest, hit.span.t0);
                        }
                    if (nearest < FLT_MAX) {
                        skipped += start;
                        toSurface += nearest;
                    }
                }
        }
        EXPECT_GT(skipped, 0.6 * toSurface) << "camera " << camera;
    }
}
