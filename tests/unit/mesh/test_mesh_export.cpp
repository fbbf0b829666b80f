// test_mesh_export.cpp — voxels back to meshes: blocky faces, octree node
// cubes, the OpenVDB isosurface, and the OBJ/PLY writers read back by our readers.
#include "test_util.h"

#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/mesh/mesh_export.h"
#include "vdbvox/vdb/vdb_mesh.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/procedural/generate.h"

#include <map>
#include <set>

using namespace vdbvox;

namespace {

DenseVolume grid(int res)
{
    return DenseVolume(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
}

/// Signed volume by the divergence theorem: positive when wound outward.
double signedVolume(const Mesh& m)
{
    double v = 0.0;
    for (const auto& t : m.triangles)
        v += glm::dot(m.positions[t[0]], glm::cross(m.positions[t[1]], m.positions[t[2]])) / 6.0;
    return v;
}

std::set<Coord> voxelSet(const Volume& v)
{
    std::set<Coord> s;
    v.forEachActive([&](const Coord& c, Rgba8) { s.insert(c); });
    return s;
}

} // namespace

TEST(MeshExport, BlockyBoxIsItsSixFacesClosedAndOutward)
{
    DenseVolume v = grid(16);
    for (int x = 2; x < 6; ++x)
        for (int y = 3; y < 6; ++y)
            for (int z = 4; z < 6; ++z) v.setVoxel(Coord(x, y, z), Rgba8(10, 20, 30, 255));
    const Mesh m = blockyMesh(v);
    // 4x3x2 voxels: 2 * (12 + 8 + 6) exposed faces, two triangles each.
    EXPECT_EQ(m.triangles.size(), 2u * 2u * (12u + 8u + 6u));
    EXPECT_TRUE(checkClosedMesh(m).problem().empty()) << checkClosedMesh(m).problem();
    const double voxel = 2.0 / 16;
    EXPECT_NEAR(signedVolume(m), 24 * voxel * voxel * voxel, 1e-9);
    for (const Rgba8 c : m.vertexColours) EXPECT_EQ(c, Rgba8(10, 20, 30, 255));
}

// The mesh of exposed faces bounds exactly the voxels: voxelizing it solid on
// the same grid gives the same voxel set back.
TEST(MeshExport, BlockyMeshVoxelizesBackToTheSameVoxels)
{
    DenseVolume v = grid(32);
    generateInto(v,
                 *parseShapeSpecs({"box:half_size=0.6;0.4;0.5", "cylinder:radius=0.3,half_height=0.9"}, Colouring()));
    const Mesh m = blockyMesh(v);
    ASSERT_TRUE(checkClosedMesh(m).problem().empty()) << checkClosedMesh(m).problem();
    GridPlacement placement;
    placement.xform = v.transform();
    placement.extent = v.extent();
    const VoxelRecords back = voxelizeSolid(m, placement);
    std::set<Coord> again;
    for (const auto& r : back) again.insert(r.coord);
    EXPECT_EQ(again, voxelSet(v));
    // A mesh built in code has no per-triangle materials (the field may be
    // empty): the surface voxelizer colours it from its vertex colours.
    ASSERT_TRUE(m.triangleMaterial.empty());
    const VoxelRecords surface = voxelizeSurface(m, placement);
    ASSERT_FALSE(surface.empty());
    EXPECT_EQ(surface.front().value, Rgba8(230, 140, 60, 255));
}

TEST(MeshExport, ObjAndPlyRoundTripThroughOurReaders)
{
    test::TempDir dir;
    DenseVolume v = grid(16);
    generateInto(v, *parseShapeSpecs({"sphere:radius=0.5,palette=rainbow,by=x"}, Colouring()));
    const Mesh m = blockyMesh(v);
    ASSERT_GT(m.triangles.size(), 100u);
    for (const char* name : {"m.obj", "m.ply"}) {
        writeMesh(m, dir.file(name));
        const Mesh r = loadMesh(dir.file(name));
        ASSERT_EQ(r.positions.size(), m.positions.size()) << name;
        ASSERT_EQ(r.triangles.size(), m.triangles.size()) << name;
        ASSERT_EQ(r.vertexColours.size(), m.vertexColours.size()) << name;
        for (size_t i = 0; i < m.positions.size(); ++i) {
            EXPECT_NEAR(glm::length(r.positions[i] - m.positions[i]), 0.0, 1e-6) << name << " vertex " << i;
            EXPECT_EQ(r.vertexColours[i], m.vertexColours[i]) << name << " vertex " << i;
        }
        EXPECT_EQ(r.triangles, m.triangles) << name;
    }
    EXPECT_EQ(dir.entryCount(), 2u) << "no temporary files left";
    EXPECT_THROW(writeMesh(m, dir.file("m.stl")), UsageError);
}

TEST(MeshExport, CellCubesAreTheNonEmptyNodesOfALevel)
{
    DenseVolume v = grid(32);
    generateInto(v, *makeShape("torus", {}), Rgba8(100, 50, 25, 255));
    for (int level : {0, 2, 4}) {
        std::set<Coord> cells;
        v.forEachActive([&](const Coord& c, Rgba8) { cells.insert(Coord(c.x >> level, c.y >> level, c.z >> level)); });
        const Mesh m = cellCubesMesh(v, Coord(0, 0, 0), level);
        EXPECT_EQ(m.triangles.size(), 12u * cells.size()) << "level " << level;
        const double edge = (2.0 / 32) * (1 << level);
        EXPECT_NEAR(signedVolume(m), double(cells.size()) * edge * edge * edge, 1e-6) << "level " << level;
    }
}

// The isosurface lies half way between occupied and empty centres: for a ball
// of voxels it is a closed, outward surface enclosing about the ball's volume.
TEST(MeshExport, IsosurfaceIsClosedOutwardAndNearTheVoxelVolume)
{
    DenseVolume v = grid(48);
    generateInto(v, *makeShape("sphere", parseShapeParams("radius=0.6")), Rgba8(200, 30, 30, 255));
    const double voxel = 2.0 / 48;
    const double voxelVolume = double(v.activeVoxelCount()) * voxel * voxel * voxel;
    for (int blur : {0, 1}) {
        const Mesh m = isosurfaceMesh(v, blur);
        ASSERT_GT(m.triangles.size(), 1000u);
        EXPECT_TRUE(checkClosedMesh(m).problem().empty()) << checkClosedMesh(m).problem();
        EXPECT_NEAR(signedVolume(m), voxelVolume, 0.08 * voxelVolume) << "blur " << blur;
        for (const Rgba8 c : m.vertexColours) ASSERT_EQ(c, Rgba8(200, 30, 30, 255));
        for (const DVec3& p : m.positions) ASSERT_NEAR(glm::length(p), 0.6, 2.0 * voxel);
    }
}
