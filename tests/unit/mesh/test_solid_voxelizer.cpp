// test_solid_voxelizer.cpp — the interior fill of closed meshes: exact counts,
// both windings, and the refusal of open meshes.
#include "test_util.h"

#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/octree/octree_volume.h"

#include <atomic>
#include <cstring>
#include <map>
#include <fstream>
#include <random>
#include <set>
#include <tuple>

using namespace vdbvox;

TEST(SolidVoxelizer, BoxInteriorIsExact)
{
    test::TempDir dir;
    test::writeBoxObj(dir.file("box.obj"), DVec3(2.3), DVec3(12.3));
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(16, 16, 16);
    const auto voxels = voxelizeSolid(loadMesh(dir.file("box.obj")), g, nullptr, 2);
    // Centres 2.5 .. 11.5 lie inside [2.3, 12.3]: 10 per axis.
    EXPECT_EQ(voxels.size(), 1000u);
    for (const auto& v : voxels) ASSERT_TRUE(CoordBBox(Coord(2, 2, 2), Coord(11, 11, 11)).contains(v.coord));
}

// Centred on a voxel centre, the sphere's meridians at 90 and 270 degrees
// project exactly onto the column line x = 24.5 and its poles onto a column:
// centres on projected edges and vertices must be counted once (top-left
// rule), or whole columns would flip.  The count matches the polyhedron's
// volume, for either winding.
TEST(SolidVoxelizer, SphereVolumeForBothWindings)
{
    const double r = 20.0;
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(48, 48, 48);
    const Mesh out = test::uvSphere(DVec3(24.5), r, 64, 128), in = test::uvSphere(DVec3(24.5), r, 64, 128, true);
    const auto a = voxelizeSolid(out, g, nullptr, 2), b = voxelizeSolid(in, g, nullptr, 1);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i].coord, b[i].coord);
    const double ball = 4.0 / 3.0 * kPi * r * r * r;
    EXPECT_NEAR(double(a.size()), ball, 0.01 * ball); // the 64x128 polyhedron is within 0.2% of the ball
}

TEST(SolidVoxelizer, OpenMeshesAreRefusedNamingTheHoles)
{
    Mesh m = test::uvSphere(DVec3(24.0), 10.0, 16, 32);
    m.triangles.pop_back(); // one triangle missing: a hole of three boundary edges
    m.triangleMaterial.pop_back();
    EXPECT_EQ(checkClosedMesh(m).boundaryEdges, 3u);
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(48, 48, 48);
    try {
        voxelizeSolid(m, g);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("3 boundary edges"), std::string::npos) << e.what();
    }
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    EXPECT_EQ(checkClosedMesh(loadMesh(bunny)).boundaryEdges, 223u); // the base's five holes
}

TEST(SolidVoxelizer, RunsHandedOutBoxByBoxBuildTheOnePassVolume)
{
    // The exact path (a closed sphere) and the winding path (the same with
    // a hole), off-centre so boxes of every size cut through them.
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(61, 57, 53);
    Mesh open = test::uvSphere(DVec3(29.3, 27.1, 25.7), 21.0, 32, 64);
    open.triangles.pop_back();
    open.triangleMaterial.pop_back();
    const Mesh closed = test::uvSphere(DVec3(29.3, 27.1, 25.7), 21.0, 32, 64);
    for (const Mesh* m : {&closed, static_cast<const Mesh*>(&open)}) {
        SolidReport report;
        const SolidRuns runs = voxelizeSolidRuns(*m, g, nullptr, 2, SolidMethod::Auto, &report);
        const VoxelRecords all = voxelizeSolid(*m, g, nullptr, 2, SolidMethod::Auto);
        const std::string which = report.method == SolidMethod::Exact ? "exact" : "winding";
        ASSERT_GT(all.size(), 30000u) << which;
        ASSERT_EQ(runs.voxelCount(), all.size()) << which;
        EXPECT_LT(runs.runCount() * 8, runs.voxelCount()) << which << ": runs grow with the surface";
        // Boxes that partition the extent give every voxel once, in order within a box.
        for (const int edge : {5, 16, 64}) {
            VoxelRecords gathered;
            for (int32_t x = 0; x < 61; x += edge)
                for (int32_t y = 0; y < 57; y += edge)
                    for (int32_t z = 0; z < 53; z += edge) {
                        const CoordBBox box(
                            Coord(x, y, z),
                            Coord(std::min(60, x + edge - 1), std::min(56, y + edge - 1), std::min(52, z + edge - 1)));
                        const size_t before = gathered.size();
                        runs.voxelsIn(box, gathered);
                        for (size_t i = before; i < gathered.size(); ++i) {
                            ASSERT_TRUE(box.contains(gathered[i].coord)) << which;
                            if (i > before) {
                                ASSERT_LT(gathered[i - 1].coord, gathered[i].coord) << which;
                            }
                        }
                    }
            std::sort(gathered.begin(), gathered.end(),
                      [](const VoxelRecord& a, const VoxelRecord& b) { return a.coord < b.coord; });
            ASSERT_EQ(gathered.size(), all.size()) << which << ", boxes of " << edge;
            for (size_t i = 0; i < all.size(); ++i) {
                ASSERT_EQ(gathered[i].coord, all[i].coord) << which;
                ASSERT_EQ(gathered[i].value, all[i].value) << which;
            }
        }
        // The octree built cube by cube from the runs is the one-pass tree.
        OctreeVolume reference(g.extent, g.xform);
        reference.insertBatch(all.data(), all.size());
        for (const int level : {2, 3, 5}) {
            auto produce = [&runs](const CoordBBox& box, VoxelRecords& out) { runs.voxelsIn(box, out); };
            const auto built = OctreeVolume::buildByChunks(g.extent, g.xform, level, produce);
            EXPECT_EQ(built->buffer(), reference.buffer()) << which << ", cubes of 2^" << level;
            // Whole cubes inside the solid as one cell each, without their voxels.
            std::atomic<int> uniformCubes{0};
            const auto shortcut = OctreeVolume::buildByChunks(g.extent, g.xform, level, produce,
                                                              [&](const CoordBBox& box, Rgba8& colour) {
                                                                  uint32_t packed = 0;
                                                                  if (!runs.uniformIn(box, packed)) return false;
                                                                  colour = Rgba8(packed);
                                                                  ++uniformCubes;
                                                                  return true;
                                                              });
            EXPECT_EQ(shortcut->buffer(), reference.buffer()) << which << ", uniform cubes of 2^" << level;
            if (level <= 3) { // (a cube of 32 does not fit inside a ball of radius 21)
                EXPECT_GT(uniformCubes.load(), 0) << which << ": the ball holds whole cubes of 2^" << level;
            }
        }
    }
}
