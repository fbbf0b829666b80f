// test_skip_grid.cpp — the empty-space skip grid: its distances, its
// occupancy, and that rays started from it give the images they gave before.
#include "../test_util.h"

#include "vdbvox/cpu_renderer.h"
#include "vdbvox/error.h"
#include "vdbvox/procedural.h"
#include "vdbvox/registry.h"
#include "vdbvox/skip_grid.h"
#include "vdbvox/start_depth.h"
#include "vdbvox/octree_bricks.h"
#include "vdbvox/octree_volume.h"
#include "vdbvox/voxelizer.h"
#include "vdbvox/mesh.h"
#include "vdbvox/render_kernel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <random>

using namespace vdbvox;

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

std::unique_ptr<Volume> makeVolume(const std::string& backend, int res)
{
    return BackendRegistry::global().require(backend).create(CoordBBox::fromDim(res, res, res),
                                                             Transform(2.0 / res, DVec3(-1.0)));
}

/// An octree view with the bricks and cube table the CPU renderer builds for
/// it per frame (owned here; the view points into them, so no copies).
struct AcceleratedOctree {
    OctreeCubeTableData table;
    std::vector<uint64_t> bricks;
    OctreeView view;
    explicit AcceleratedOctree(const OctreeView& plain)
        : table(OctreeCubeTableData::build(plain)), bricks(buildOctreeBricks(plain)), view(plain)
    {
        view.cubes = table.view();
        view.brickMasks = bricks.data();
    }
    AcceleratedOctree(const AcceleratedOctree&) = delete;
    AcceleratedOctree& operator=(const AcceleratedOctree&) = delete;
};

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
        const SkipGrid g = SkipGrid::build(v->view());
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
    EXPECT_FALSE(SkipGrid::build(dense->view()).enabled());
    auto empty = makeVolume("octree", 16);
    EXPECT_FALSE(SkipGrid::build(empty->view()).enabled());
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
            s.lights = {autoLight(*v, s.camera)};
            s.threads = 2;
            s.acceleration = true;
            const RenderResult with = CpuRenderer().render(*v, s);
            s.acceleration = false;
            const RenderResult without = CpuRenderer().render(*v, s);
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
    const RenderResult with = CpuRenderer().render(*v, s);
    s.acceleration = false;
    const RenderResult without = CpuRenderer().render(*v, s);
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
    const std::vector<VoxelRecord> voxels = voxelizeSurface(mesh, grid, nullptr, 2);
    for (const std::string backend : {"octree", "vdb"}) {
        auto v = BackendRegistry::global().require(backend).create(grid.extent, grid.xform);
        v->insertBatch(voxels.data(), voxels.size());
        DVec3 lo, hi;
        worldBoundsOf(*v, lo, hi);
        const DVec3 centre = 0.5 * (lo + hi);
        for (int view = 0; view < 2; ++view) {
            RenderSettings s;
            s.camera = autoFrameCamera(*v, 480, 270);
            // The second view from below and behind, with shadow rays.
            if (view == 1) s.camera.lookAt(centre + 1.6 * glm::length(hi - lo) * DVec3(-0.5, -0.4, -0.77), centre);
            s.lights = {autoLight(*v, s.camera)};
            s.shadows = view == 1;
            s.threads = 2;
            const RenderResult with = CpuRenderer().render(*v, s);
            s.acceleration = false;
            const RenderResult without = CpuRenderer().render(*v, s);
            std::string first;
            EXPECT_EQ(test::countDifferentPixels(with.image, without.image, &first), 0u)
                << backend << " view " << view << ": " << first;
        }
    }
}

// The octree's bricks answer every voxel as the tree does: walk to each voxel
// of a volume with scattered voxels, a solid block (uniform merged nodes) and
// a shell, and compare what the brick says with getVoxel.
TEST(OctreeBricks, EveryVoxelReadsAsInTheTree)
{
    auto v = makeVolume("octree", 64);
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> pos(0, 63);
    for (int i = 0; i < 2000; ++i) v->setVoxel(Coord(pos(rng), pos(rng), pos(rng)), Rgba8(uint8_t(i), 7, 9, 255));
    generateInto(*v, *makeShape("box", parseShapeParams("center=-0.4;-0.4;-0.4,half_size=0.3;0.3;0.3")),
                 Rgba8(1, 2, 3, 255));
    generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.4;0.4;0.4,radius=0.3")), Rgba8(4, 5, 6, 128));
    OctreeView view = std::get<OctreeView>(v->view());
    const std::vector<uint64_t> bricks = buildOctreeBricks(view);
    ASSERT_EQ(bricks.size(), size_t(view.header.levels[kOctreeBrickLevel].nodeCount) * kOctreeBrickWords);
    view.brickMasks = bricks.data();
    OctreeView::Walker walker(view, true);
    size_t inBricks = 0;
    for (int z = 0; z < 64; ++z)
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const int32_t p[3] = {x, y, z};
                int log2Size = 0;
                uint32_t colour = walker.cellAt(p, log2Size);
                if (walker.brick) {
                    ASSERT_EQ(log2Size, kOctreeBrickLevel);
                    const int32_t rel[3] = {x & 7, y & 7, z & 7}; // the tree's corner is 0 here
                    colour = walker.brickVoxel(rel);
                    ++inBricks;
                }
                ASSERT_EQ(Rgba8(colour).normalized(), v->getVoxel(Coord(x, y, z))) << x << "," << y << "," << z;
            }
    EXPECT_GT(inBricks, 10000u);
    EXPECT_LT(inBricks, size_t(64 * 64 * 64)); // the solid block's big uniform cells are no bricks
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
        s.lights = {autoLight(*v, s.camera)};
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

// The cube table answers as a descent from the root: walk every voxel (in an
// order that keeps leaving and re-entering cubes) with and without it, for
// the plain walk and the brick walk.
TEST(OctreeCubeTable, AnswersAsTheDescentFromTheRoot)
{
    auto v = makeVolume("octree", 96);
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> pos(0, 95);
    for (int i = 0; i < 60; ++i) v->setVoxel(Coord(pos(rng), pos(rng), pos(rng)), Rgba8(uint8_t(i), 3, 4, 255));
    generateInto(*v, *makeShape("box", parseShapeParams("center=-0.3;-0.2;-0.4,half_size=0.5;0.4;0.3")),
                 Rgba8(1, 2, 3, 255));
    OctreeView plain = std::get<OctreeView>(v->view());
    const AcceleratedOctree accelerated(plain);
    ASSERT_TRUE(accelerated.table.enabled());
    const OctreeView& withTable = accelerated.view;
    OctreeView::Walker a(plain), b(withTable), c(withTable, true);
    size_t tableCells = 0;
    std::uniform_int_distribution<int> jump(0, 95);
    for (int i = 0; i < 200000; ++i) {
        // Mostly neighbours (as a ray walks), sometimes a jump anywhere.
        static int32_t p[3] = {0, 0, 0};
        if (i % 7 == 0) {
            p[0] = jump(rng);
            p[1] = jump(rng);
            p[2] = jump(rng);
        } else {
            const int axis = i % 3;
            p[axis] = std::min(95, std::max(0, p[axis] + ((i / 3) % 2 ? 1 : -1) * (1 + (i % 5))));
        }
        int la = 0, lb = 0, lc = 0;
        const uint32_t ca = a.cellAt(p, la), cb = b.cellAt(p, lb);
        ASSERT_EQ(ca, cb) << p[0] << "," << p[1] << "," << p[2];
        ASSERT_EQ(la, lb) << p[0] << "," << p[1] << "," << p[2];
        uint32_t cc = c.cellAt(p, lc);
        if (c.brick) {
            const int32_t rel[3] = {p[0] & 7, p[1] & 7, p[2] & 7};
            cc = c.brickVoxel(rel);
            ASSERT_EQ(Rgba8(cc).normalized(), v->getVoxel(Coord(p[0], p[1], p[2])));
        } else {
            ASSERT_EQ(cc, ca);
            ASSERT_EQ(lc, la);
            tableCells += la >= kOctreeBrickLevel;
        }
    }
    EXPECT_GT(tableCells, 1000u);
}

namespace {

/// A volume that exercises every kind of cube a brick grid holds: scattered
/// voxels (bricks), a solid block (uniform cells of 8^3 and larger), a
/// translucent shell, and empty space of every size between them.
std::unique_ptr<Volume> mixedOctree(int res)
{
    auto v = makeVolume("octree", res);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> pos(0, res - 1);
    for (int i = 0; i < 400; ++i) v->setVoxel(Coord(pos(rng), pos(rng), pos(rng)), Rgba8(uint8_t(i), 9, 200, 255));
    generateInto(*v, *makeShape("box", parseShapeParams("center=-0.35;-0.3;-0.4,half_size=0.4;0.35;0.3")),
                 Rgba8(1, 2, 3, 255));
    generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.45;0.4;0.4,radius=0.3")), Rgba8(40, 50, 60, 128));
    return v;
}

/// Rays from all around and inside, including the ones that make ties: from
/// integer points along diagonals and axes (through cube edges and corners).
std::vector<Ray> testRays(int res, int count)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.5f * res, 1.5f * res), dir(-1.0f, 1.0f);
    std::uniform_int_distribution<int> cell(-8, res + 8), pick(0, 12);
    std::vector<Ray> rays;
    const Vec3 exact[] = {{1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {1, 0, 0}, {0, 0, -1}, {-1, 1, 1}, {1, -2, 0}, {2, 1, -1}};
    for (int i = 0; i < count; ++i) {
        Ray r;
        if (i % 3 == 0) {
            r.origin = Vec3(float(cell(rng)), float(cell(rng)), float(cell(rng)));
            r.dir = glm::normalize(exact[pick(rng) % 8]);
        } else {
            r.origin = Vec3(u(rng), u(rng), u(rng));
            Vec3 d(dir(rng), dir(rng), dir(rng));
            // Half of them aimed at a point inside, so that most meet something.
            if (i % 3 == 1) d = Vec3(float(cell(rng)), float(cell(rng)), float(cell(rng))) - r.origin;
            if (i % 5 == 0) d[pick(rng) % 3] = 0.0f;
            if (glm::length(d) < 1e-3f) d = Vec3(0.3f, -0.2f, 0.9f);
            r.dir = glm::normalize(d);
        }
        r.tmin = i % 4 == 0 ? 0.0f : 0.25f * float(pick(rng));
        rays.push_back(r);
    }
    return rays;
}

} // namespace

// The two-level brick DDA is a faster way to the same first span: the same
// voxel, value, entry time and entered face as the octree's plain
// walk (which the backend tests hold to the dense view), and the same answer
// for shadow rays, on rays chosen to tie at cube edges and corners.
TEST(OctreeBrickGrid, FirstSpansAreThePlainWalksBitForBit)
{
    constexpr int res = 96;
    auto v = mixedOctree(res);
    const OctreeView plain = std::get<OctreeView>(v->view());
    const AcceleratedOctree accelerated(plain);
    const OctreeView& fast = accelerated.view;
    ASSERT_TRUE(fast.hasBrickGrid());
    ASSERT_FALSE(plain.hasBrickGrid());
    size_t hits = 0, uniformHits = 0, tieHits = 0;
    const std::vector<Ray> rays = testRays(res, 40000);
    for (size_t i = 0; i < rays.size(); ++i) {
        const Ray& ray = rays[i];
        detail::FirstHitVisitor a, b;
        OctreeView::Walker walker(plain);
        marchCells(ray, plain.bounds(), walker, a, 1u << 20);
        marchBrickGrid(ray, fast.bounds(), OctreeView::BrickGrid(fast), b, 1u << 20);
        ASSERT_EQ(a.hit, b.hit) << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z;
        detail::OcclusionVisitor oa, ob;
        OctreeView::Walker walker2(plain);
        marchCells(ray, plain.bounds(), walker2, oa, 1u << 20);
        fast.march(ray, ob);
        ASSERT_EQ(oa.occluded, ob.occluded);
        if (!a.hit) continue;
        ++hits;
        if (i % 3 == 0) ++tieHits;
        if (a.span.value == Rgba8(1, 2, 3, 255)) ++uniformHits;
        const auto where = [&] {
            return ::testing::Message() << "ray " << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z
                                        << " dir " << ray.dir.x << "," << ray.dir.y << "," << ray.dir.z;
        };
        ASSERT_EQ(a.span.voxel, b.span.voxel) << where();
        ASSERT_EQ(a.span.value, b.span.value) << where();
        ASSERT_EQ(a.span.t0, b.span.t0) << where();
        // A uniform cell below level 3 is reported voxel by voxel (as
        // StopsAtFirstSpan allows): the span may end sooner, never later.
        ASSERT_LE(b.span.t1, a.span.t1) << where();
        ASSERT_GE(b.span.t1, b.span.t0) << where();
        ASSERT_EQ(a.span.enteredAxis, b.span.enteredAxis) << where();
    }
    EXPECT_GT(hits, 4000u) << hits;
    EXPECT_GT(tieHits, 300u) << tieHits;         // rays along lattice directions from lattice points
    EXPECT_GT(uniformHits, 500u) << uniformHits; // the solid block's uniform cells were met, not only bricks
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
    const SkipGrid grid = SkipGrid::build(view);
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

// The start-depth map may only start rays where nothing lies before: every
// pixel's first voxel (plain walk) begins at least half a voxel after its
// block's value and ends before its far bound, a block of +infinity has no
// hit at all, and the map must do
// its work (most of the way to the surface skipped, most empty pixels known
// empty, the octree's bricks tighter than whole cubes).
TEST(StartDepthMap, NoRayMeetsAVoxelBeforeItsBlocksDepth)
{
    constexpr int res = 128;
    struct Case {
        DVec3 eye;
        double fov;
    };
    // Outside, close (cubes reach behind the eye's plane), and inside the bounds.
    const Case cases[] = {{{2.2, 1.4, 2.8}, 40.0}, {{0.9, 0.2, 0.7}, 90.0}, {{0.05, 0.6, -0.1}, 70.0}};
    // Scattered voxels everywhere (the hard case), and one torus (where most
    // of the image is known to be empty).
    for (const bool scattered : {true, false}) {
        std::unique_ptr<Volume> v = scattered ? mixedOctree(res) : makeVolume("octree", res);
        if (!scattered) generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
        const OctreeView octree = std::get<OctreeView>(v->view());
        const SkipGrid grid = SkipGrid::build(octree);
        ASSERT_TRUE(grid.enabled());
        Vec3 lo, hi;
        indexBoxCorners(octree.bounds(), lo, hi);
        const AcceleratedOctree accelerated(octree);
        const OctreeView& fast = accelerated.view;
        ASSERT_TRUE(StartDepthMap::sharesCubes(grid.view(), fast));
        for (const Case& c : cases) {
            RenderSettings s;
            s.camera = Camera(160, 120, c.fov);
            s.camera.lookAt(c.eye, DVec3(0.1, 0.0, -0.1));
            const FrameParams fp = makeFrameParams(s, v->transform());
            double skippedBy[2] = {0.0, 0.0};
            for (const bool withBricks : {false, true}) {
                const StartDepthMap map = StartDepthMap::build(grid.view(), lo, hi, fp.rays, fp.width, fp.height,
                                                               withBricks ? &fast : nullptr);
                ASSERT_TRUE(map.enabled());
                double skipped = 0.0, toSurface = 0.0;
                size_t empty = 0, knownEmpty = 0;
                for (int y = 0; y < fp.height; ++y)
                    for (int x = 0; x < fp.width; ++x) {
                        const Ray ray = fp.rays.ray(x, y);
                        detail::FirstHitVisitor hit;
                        octree.march(ray, hit);
                        const float start = map.at(x, y);
                        if (!hit.hit) {
                            ++empty;
                            if (std::isinf(start)) ++knownEmpty;
                            continue;
                        }
                        // Half a voxel clear: the point at `start` is at least
                        // 0.5 (L-infinity) from the voxel entered at t0.
                        const float inf = std::max({std::fabs(ray.dir.x), std::fabs(ray.dir.y), std::fabs(ray.dir.z)});
                        ASSERT_LE(start, hit.span.t0 - 0.5f / inf)
                            << "eye " << c.eye.x << " bricks " << withBricks << " pixel " << x << "," << y;
                        // And the whole first voxel lies before the block's far bound.
                        const Vec3 vlo(float(hit.span.voxel.x), float(hit.span.voxel.y), float(hit.span.voxel.z));
                        float v0 = 0.0f, v1 = 0.0f;
                        ASSERT_TRUE(clipRayToBox(ray, vlo, vlo + Vec3(1.0f), v0, v1));
                        ASSERT_LE(v1, map.farAt(x, y)) << "eye " << c.eye.x << " pixel " << x << "," << y;
                        skipped += std::max(0.0f, start);
                        toSurface += hit.span.t0;
                    }
                skippedBy[withBricks ? 1 : 0] = skipped;
                if (c.eye.x > 1.0) {
                    const double share = (scattered ? 0.7 : 0.85) + (withBricks ? 0.05 : 0.0);
                    EXPECT_GT(skipped, share * toSurface) << skipped << " of " << toSurface << " bricks " << withBricks;
                    if (!scattered) {
                        EXPECT_GT(knownEmpty, empty / 2) << knownEmpty << " of " << empty;
                    }
                }
            }
            EXPECT_GT(skippedBy[1], skippedBy[0]) << "eye " << c.eye.x; // the bricks' boxes are tighter
        }
        if (scattered) continue;
        // Orthographic cameras get no map (their rays use the tile beams).
        RenderSettings s;
        s.camera = Camera(32, 32, 40.0);
        s.camera.setOrthographic(2.0);
        const FrameParams fp = makeFrameParams(s, v->transform());
        EXPECT_FALSE(StartDepthMap::build(grid.view(), lo, hi, fp.rays, fp.width, fp.height).enabled());
    }
}
