// test_octree_acceleration.cpp — the octree's bricks, cube table and
// two-level brick DDA answer exactly as the tree and its plain walk.
#include "render_lanes.h"
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/system.h"
#include "vdbvox/render/accel/octree_acceleration.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/views/octree_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace vdbvox;
using vdbvox::test::AcceleratedOctree;
using vdbvox::test::makeVolume;
using vdbvox::test::mixedOctree;
using vdbvox::test::testRays;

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
    const OctreeBricks bricks = OctreeBricks::build(view);
    ASSERT_EQ(bricks.bytes(),
              size_t(view.header.levels[kOctreeBrickLevel].nodeCount) * kOctreeBrickWords * sizeof(uint64_t));
    view.bricks = bricks.view();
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

// The start-depth map's refinement of the octree's cubes: a cube that is a
// level-3 node answers with its brick's bits, exactly the voxels set; a
// uniform cell is whole or empty as its colour says — on scattered voxels
// (bricks of one to a few), a sphere's shell and a solid block (full bricks
// and uniform cells).
TEST(OctreeBrickRefinement, AnswersAreTheVoxels)
{
    for (const bool scattered : {true, false}) {
        std::unique_ptr<Volume> v = scattered ? mixedOctree(64) : makeVolume("octree", 64);
        if (!scattered) {
            generateInto(*v, *makeShape("sphere", parseShapeParams("radius=0.8")), Rgba8(90, 160, 250, 255));
            for (int z = 40; z < 60; ++z)
                for (int y = 3; y < 29; ++y)
                    for (int x = 5; x < 20; ++x) v->setVoxel(Coord(x, y, z), Rgba8(200, 60, 60, 255));
        }
        const AcceleratedOctree accelerated(std::get<OctreeView>(v->view()));
        const OctreeCubeTableView& table = accelerated.view.cubes;
        ASSERT_TRUE(table.enabled());
        const OctreeBrickRefinement refinement(accelerated.view);
        EXPECT_GT(vdbvox::test::expectRefinementIsTheVoxels(refinement, table.origin, table.dims, *v), 40u);
    }
}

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

namespace {

/// The renderer's SIMD lanes against the scalar brick walk on `rays`
/// through `view`: the same first span and the same step count for every
/// ray, in every copy of the lanes this CPU runs (x86-64-v2, AVX2, AVX-512).
/// Returns the rays that hit.
size_t expectLanesWalkAsTheScalarWalk(const OctreeView& view, const std::vector<Ray>& rays)
{
    const std::vector<FirstHitRecord> scalar = walkFirstHits(view, rays, RaySimd::Off);
    size_t hits = 0;
    for (const FirstHitRecord& r : scalar) hits += r.hit;
    for (RaySimd simd : test::laneCopiesOfThisCpu()) {
        const std::vector<FirstHitRecord> packed = walkFirstHits(view, rays, simd);
        EXPECT_EQ(packed.size(), scalar.size());
        for (size_t i = 0; i < rays.size() && i < packed.size(); ++i) {
            const FirstHitRecord &a = scalar[i], &b = packed[i];
            const std::string where = std::string(raySimdName(simd)) + " ray " + std::to_string(i);
            EXPECT_EQ(a.hit, b.hit) << where;
            EXPECT_EQ(a.steps, b.steps) << where;
            if (!a.hit || !b.hit) continue;
            EXPECT_EQ(a.span.voxel, b.span.voxel) << where;
            EXPECT_EQ(a.span.value, b.span.value) << where;
            EXPECT_EQ(a.span.t0, b.span.t0) << where;
            EXPECT_EQ(a.span.t1, b.span.t1) << where;
            EXPECT_EQ(a.span.enteredAxis, b.span.enteredAxis) << where;
            if (::testing::Test::HasFailure()) return hits; // one ray's report is enough
        }
    }
    return hits;
}

} // namespace

// The renderer's SIMD lanes (render/src/packet_march.h) against the scalar
// brick walk on the same tie-prone rays.
TEST(OctreeBrickGrid, SimdLanesWalkAsTheScalarWalk)
{
    constexpr int res = 96;
    auto v = mixedOctree(res);
    const AcceleratedOctree accelerated(std::get<OctreeView>(v->view()));
    const std::vector<Ray> rays = testRays(res, 40000);
    EXPECT_GT(expectLanesWalkAsTheScalarWalk(accelerated.view, rays), 4000u);
    // A view without its cube table has no brick walk for the lanes.
    EXPECT_THROW(walkFirstHits(v->view(), rays, RaySimd::Sse4), Error);
}

// Far-apart clusters leave empty cells of 64^3 and more inside the bounds,
// which the lanes cross in lanes (crossEmptyCells) and the scalar walk by
// crossBrickGridCell: the same voxels, times and steps on rays through them.
TEST(OctreeBrickGrid, SimdLanesCrossLargeEmptyCellsAsTheScalarWalk)
{
    constexpr int res = 256;
    auto v = makeVolume("octree", res);
    for (int z = 2; z < 8; ++z)
        for (int y = 2; y < 8; ++y)
            for (int x = 2; x < 8; ++x) v->setVoxel(Coord(x, y, z), Rgba8(200, 10, 10, 255));
    for (const Coord c : {Coord(250, 250, 250), Coord(3, 249, 130), Coord(140, 5, 247), Coord(129, 128, 127),
                          Coord(64, 192, 64), Coord(191, 63, 200)})
        v->setVoxel(c, Rgba8(uint8_t(c.x), uint8_t(c.y), 90, 255));
    generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.55;-0.5;0.4,radius=0.3")), Rgba8(9, 80, 9, 255));
    generateInto(*v, *makeShape("box", parseShapeParams("center=-0.6;0.6;-0.55,half_size=0.2;0.25;0.2")),
                 Rgba8(9, 9, 80, 255));
    const AcceleratedOctree accelerated(std::get<OctreeView>(v->view()));
    const OctreeCubeTableView& table = accelerated.view.cubes;
    ASSERT_TRUE(table.enabled());
    size_t bigEmpty = 0;
    for (int64_t i = 0; i < int64_t(table.dims[0]) * table.dims[1] * table.dims[2]; ++i)
        bigEmpty += table.kind[i] != OctreeCubeTableView::kCubeNode && table.kind[i] >= kCellStepLog2 &&
                    (table.value[i] & 0xffu) == 0u;
    ASSERT_GT(bigEmpty, 1000u) << "the scene has no empty cells the walks cross in one step";
    EXPECT_GT(expectLanesWalkAsTheScalarWalk(accelerated.view, testRays(res, 30000)), 1000u);
}
