// test_brick_normals.cpp — the table from brick ids to stored-normal bricks
// (render/accel/brick_normals.h) gives every voxel the entry NormalView gives
// it, and stays empty where it cannot; the bricks' bands
// (views/brick_band.h) change no hit and no pixel, only steps.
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
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/render/render_kernel.h"

#include <gtest/gtest.h>

#include <random>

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

namespace {

/// Two spheres (one inside out) voxelized as convert --store-normals does:
/// surface voxels with their triangles' normals and contours; `solid`
/// fills the insides too, whose voxels carry no normal.
std::unique_ptr<Volume> meshVolume(int res, bool solid, const char* backend = "octree")
{
    Mesh m = test::uvSphere(DVec3(-0.25, 0.0, 0.0), 0.45, 20, 40);
    const Mesh other = test::uvSphere(DVec3(0.45, 0.15, 0.05), 0.25, 14, 28);
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), other.positions.begin(), other.positions.end());
    for (const auto& t : other.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    const GridPlacement grid = placeGrid(m, res);
    auto v = BackendRegistry::global().require(backend).create(grid.extent, grid.xform);
    std::vector<NormalRecord> normals;
    const VoxelRecords surface = voxelizeSurface(m, grid, nullptr, 2, SurfaceMode::Conservative, &normals);
    if (solid) {
        const VoxelRecords inside = voxelizeSolid(m, grid);
        v->insertBatch(inside.data(), inside.size());
    }
    v->insertBatch(surface.data(), surface.size());
    v->setNormals(NormalField::build(std::move(normals)));
    EXPECT_TRUE(v->normals()->hasContours());
    return v;
}

} // namespace

// The bands only skip what the contours would pass over: every ray, walked
// with its bricks' bands and without, takes the same voxel at the same
// parameter (so the same pixel), in no more steps — and in far fewer over
// all, or the bands would not be used.  Rays from all round the model, from
// inside it, and grazing it.
TEST(BrickBands, ContourWalksSkipOnlyWhatTheirContoursPass)
{
    for (const bool solid : {false, true}) {
        const auto v = meshVolume(72, solid);
        const AcceleratedOctree accel(std::get<OctreeView>(v->view()));
        ASSERT_TRUE(accel.view.walksBricks());
        const NormalView& normals = v->normals()->view();
        const BrickNormals table = BrickNormals::build(accel.view.brickGrid(), normals);
        ASSERT_NE(table.view().bands, nullptr);
        EXPECT_GT(table.bandCount(), 50u);
        const CoordBBox box = accel.view.bounds();
        std::mt19937 rng(solid ? 5 : 3);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        auto inBox = [&](float grow) {
            Vec3 p;
            for (int a = 0; a < 3; ++a) {
                const float lo = float(box.min[a]) - grow, hi = float(box.max[a] + 1) + grow;
                p[a] = lo + (hi - lo) * unit(rng);
            }
            return p;
        };
        uint64_t stepsWith = 0, stepsWithout = 0;
        size_t hits = 0;
        for (int i = 0; i < 6000; ++i) {
            // Outside the box towards a point in it; a third from inside it.
            const Vec3 from = i % 3 == 0 ? inBox(-20.0f) : inBox(60.0f);
            const Vec3 to = inBox(0.0f);
            Ray ray;
            ray.origin = from;
            ray.dir = glm::normalize(to - from);
            NormalCursor c1, c2;
            detail::SurfaceHitVisitor banded(ray, normals, c1, table.view().bands);
            detail::SurfaceHitVisitor plain(ray, normals, c2, nullptr);
            const uint32_t a = accel.view.march(ray, banded) + banded.passed;
            const uint32_t b = accel.view.march(ray, plain) + plain.passed;
            ASSERT_EQ(banded.hit, plain.hit) << "ray " << i;
            if (plain.hit) {
                ++hits;
                ASSERT_EQ(banded.span.voxel, plain.span.voxel) << "ray " << i;
                ASSERT_EQ(banded.span.t0, plain.span.t0) << "ray " << i;
                ASSERT_EQ(banded.span.t1, plain.span.t1) << "ray " << i;
                ASSERT_EQ(banded.span.enteredAxis, plain.span.enteredAxis) << "ray " << i;
                ASSERT_EQ(banded.entry, plain.entry) << "ray " << i;
            }
            ASSERT_LE(a, b) << "ray " << i;
            stepsWith += a;
            stepsWithout += b;
        }
        EXPECT_GT(hits, 2000u);
        EXPECT_LT(double(stepsWith), 0.8 * double(stepsWithout)) << (solid ? "solid" : "surface");
    }
}

// Frames of mesh volumes with contours (octree and DAG, whose grids have
// occupancy words and so bands), bands and all: the SIMD lanes walk
// as the single rays do (the same pixels and steps), and both give the
// frame without acceleration (no bands, no start depths) — on cameras
// around, below, inside and grazing the model, with a shadowing light.
TEST(BrickBands, FramesWithBandsAreTheFramesWithout)
{
    for (const char* backend : {"octree", "dag"}) {
        SCOPED_TRACE(backend);
        const auto v = meshVolume(64, false, backend);
        const DVec3 eyes[] = {DVec3(1.6, 0.7, 1.9),   DVec3(0.1, -1.8, 0.4),  DVec3(-0.25, 0.05, 0.1),
                              DVec3(-0.2, 0.47, 1.4), DVec3(2.2, 0.16, 0.05), DVec3(-1.3, 1.1, -1.5)};
        const DVec3 targets[] = {DVec3(0.0),
                                 DVec3(0.05, 0.0, 0.0),
                                 DVec3(0.6, 0.3, 0.9),
                                 DVec3(-0.2, 0.45, -1.0),
                                 DVec3(0.45, 0.15, 0.05),
                                 DVec3(0.1, -0.2, 0.2)};
        for (int k = 0; k < 6; ++k) {
            RenderSettings s;
            s.camera = Camera(64, 48, k == 2 ? 90.0 : 40.0);
            s.camera.lookAt(eyes[k], targets[k]);
            s.lights = {PointLight()};
            s.lights[0].position = Vec3(0.3f, 2.0f, 1.2f);
            s.shadows = k % 2 == 0;
            s.storedNormals = v->normals()->view();
            s.keepStepImage = true;
            s.threads = 2;
            s.simd = RaySimd::Off;
            s.acceleration = false;
            const RenderResult bare = CpuRenderer().render(v->view(), v->transform(), s);
            EXPECT_EQ(bare.brickBands, 0u);
            s.acceleration = true;
            if (s.shadows) CpuRenderer().render(v->view(), v->transform(), s); // the light's fine clearance map
            const RenderResult single = CpuRenderer().render(v->view(), v->transform(), s);
            EXPECT_GT(single.brickBands, 20u) << "camera " << k;
            std::string first;
            EXPECT_EQ(test::countDifferentPixels(single.image, bare.image, &first), 0u)
                << "camera " << k << ": " << first;
            for (RaySimd simd : test::laneCopiesOfThisCpu()) {
                s.simd = simd;
                const RenderResult packed = CpuRenderer().render(v->view(), v->transform(), s);
                EXPECT_EQ(test::countDifferentPixels(packed.image, single.image, &first), 0u)
                    << "camera " << k << ", " << raySimdName(simd) << ": " << first;
                EXPECT_EQ(packed.steps, single.steps) << "camera " << k << ", " << raySimdName(simd);
            }
            size_t covered = 0;
            for (const Vec4& px : single.image.pixels()) covered += px.w > 0.0f ? 1u : 0u;
            EXPECT_GT(covered, 100u) << "camera " << k << " sees the model";
        }
    }
}
