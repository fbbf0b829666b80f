// test_brick_normals.cpp — the per-frame table from brick ids to stored-normal
// bricks (render/accel/brick_normals.h) gives every voxel the entry
// NormalView gives it, and stays empty where it cannot.
#include "render_lanes.h"
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/base/system.h"
#include "vdbvox/render/accel/brick_normals.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/views/octree_view.h"
#include "vdbvox/volume/normal_field.h"

#include <gtest/gtest.h>

using namespace vdbvox;
using vdbvox::test::AcceleratedOctree;

namespace {

/// A torus with its gradient as stored normals, in an octree over `extent`.
std::unique_ptr<Volume> normalTorus(const CoordBBox& extent)
{
    auto v = BackendRegistry::global().require("octree").create(extent, Transform(2.0 / 48.0, DVec3(-1.0)));
    const auto leaf = makeLeaf(makeShape("torus", {}), Colouring());
    generateInto(*v, *leaf);
    EXPECT_GT(storeSceneNormals(*v, *leaf), 500u);
    return v;
}

} // namespace

// Every occupied voxel of every brick: the table's normal brick answers as
// NormalView's own lookup does (an entry where the voxel has a normal, none
// elsewhere).
TEST(BrickNormals, EveryBrickVoxelFindsItsOwnEntry)
{
    const auto v = normalTorus(CoordBBox::fromDim(48, 48, 48));
    const AcceleratedOctree accel(std::get<OctreeView>(v->view()));
    const OctreeView::BrickGrid grid = accel.view.brickGrid();
    const NormalView& normals = v->normals()->view();
    const BrickNormals table = BrickNormals::build(grid, normals);
    ASSERT_TRUE(table.enabled());
    const BrickNormalsView t = table.view();
    size_t withNormal = 0, without = 0;
    for (int32_t z = 0; z < grid.dims[2]; ++z)
        for (int32_t y = 0; y < grid.dims[1]; ++y)
            for (int32_t x = 0; x < grid.dims[0]; ++x) {
                const int64_t cube = (int64_t(z) * grid.dims[1] + y) * grid.dims[0] + x;
                if (grid.kind(cube) != kBrickCube) continue;
                const uint32_t id = grid.value(cube);
                for (int32_t k = 0; k < 512; ++k) {
                    const int32_t rel[3] = {k & 7, (k >> 3) & 7, k >> 6};
                    if (!grid.occupied(id, rel)) continue;
                    const Coord c(grid.origin[0] + 8 * x + rel[0], grid.origin[1] + 8 * y + rel[1],
                                  grid.origin[2] + 8 * z + rel[2]);
                    uint32_t want = 0, got = 0;
                    const bool has = normals.entry(c, want);
                    const uint32_t nb = t.normalBrickOf[id];
                    const bool found = nb != BrickNormalsView::kNone && normals.entryIn(*normals.brickAt(nb), c, got);
                    ASSERT_EQ(found, has) << c.x << "," << c.y << "," << c.z;
                    if (has) {
                        EXPECT_EQ(got, want);
                    }
                    ++(has ? withNormal : without);
                }
            }
    EXPECT_GT(withNormal, 500u);
    EXPECT_GT(without, 100u) << "the torus's interior voxels in surface bricks carry no normal";
}

// A grid whose cubes straddle the normal bricks (an extent starting off a
// multiple of 8) gets no table, and neither does a frame without normals.
TEST(BrickNormals, NoTableWhereCubesStraddleNormalBricks)
{
    const auto v = normalTorus(CoordBBox(Coord(-3, 5, 1), Coord(44, 52, 48)));
    const AcceleratedOctree accel(std::get<OctreeView>(v->view()));
    const OctreeView::BrickGrid grid = accel.view.brickGrid();
    ASSERT_TRUE(accel.view.hasBrickGrid());
    const bool aligned = (grid.origin[0] & 7) == 0 && (grid.origin[1] & 7) == 0 && (grid.origin[2] & 7) == 0;
    ASSERT_FALSE(aligned) << "the octree's cubes start at the extent here: " << grid.origin[0];
    EXPECT_FALSE(BrickNormals::build(grid, v->normals()->view()).enabled());
    EXPECT_FALSE(BrickNormals::build(grid, NormalView()).enabled());

    // Without the table the lanes ask NormalView, and still walk as one ray does.
    RenderSettings s;
    s.camera = Camera(61, 43, 50.0);
    s.camera.lookAt(DVec3(1.9, 1.1, 2.3), DVec3(0.02, -0.05, 0.0));
    s.lights = {PointLight()};
    s.lights[0].position = Vec3(1.5f, 2.5f, 1.0f);
    s.storedNormals = v->normals()->view();
    s.keepStepImage = true;
    s.threads = 2;
    s.simd = RaySimd::Off;
    const RenderResult single = CpuRenderer().render(v->view(), v->transform(), s);
    for (RaySimd simd : test::laneCopiesOfThisCpu()) {
        s.simd = simd;
        const RenderResult packed = CpuRenderer().render(v->view(), v->transform(), s);
        ASSERT_NE(packed.traversal, "single rays");
        EXPECT_EQ(test::countDifferentPixels(packed.image, single.image), 0u) << raySimdName(simd);
        EXPECT_EQ(packed.steps, single.steps) << raySimdName(simd);
    }
    size_t covered = 0;
    for (const Vec4& px : single.image.pixels()) covered += px.w > 0.0f ? 1u : 0u;
    EXPECT_GT(covered, 300u) << "the torus is in the picture";
}
