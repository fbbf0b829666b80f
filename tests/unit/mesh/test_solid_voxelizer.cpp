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
