// test_mesh.cpp — mesh readers (located errors) and the conservative surface
// voxelizer against analytic counts and sampled surface points.
#include "../test_util.h"

#include "vdbvox/error.h"
#include "vdbvox/image.h"
#include "vdbvox/mesh.h"
#include "vdbvox/registry.h"
#include "vdbvox/voxelizer.h"

#include <cstring>
#include <map>
#include <fstream>
#include <random>
#include <set>
#include <tuple>

using namespace vdbvox;

namespace {

std::string errorOf(const std::string& path)
{
    try {
        loadMesh(path);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << path << " loaded";
    return {};
}

/// An axis-aligned box [lo, hi] as 6 quads in OBJ (exercises polygon fans).
void writeBoxObj(const std::string& path, const DVec3& lo, const DVec3& hi, const std::string& extra = "")
{
    std::ofstream out(path);
    out << extra;
    for (int i = 0; i < 8; ++i)
        out << "v " << (i & 1 ? hi.x : lo.x) << ' ' << (i & 2 ? hi.y : lo.y) << ' ' << (i & 4 ? hi.z : lo.z) << "\n";
    out << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
}

#define REQUIRE_SHARED(var, rel)                                                                                       \
    const std::string var = test::sharedData(rel);                                                                     \
    if (var.empty()) GTEST_SKIP() << "../shared/data/" << rel << " is not present"

} // namespace

TEST(MeshIo, ObjPolygonsNegativeIndicesContinuationsAndMaterials)
{
    test::TempDir dir;
    std::ofstream(dir.file("m.mtl")) << "newmtl red\nKd 1 0 0\nnewmtl half\nKd 0 0 1\nd 0.5\n";
    std::ofstream(dir.file("m.obj")) << "mtllib m.mtl\n"
                                        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 \\\n 0\n"
                                        "usemtl red\nf 1 2 3 4\n"
                                        "usemtl half\nf -4 -2 -1\n"
                                        "f 1/1/1 2/2/2 2/2/2\n"; // degenerate: skipped, counted
    const Mesh m = loadMesh(dir.file("m.obj"));
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[3], DVec3(0, 1, 0));
    ASSERT_EQ(m.triangles.size(), 3u);
    EXPECT_EQ(m.skippedTriangles, 1u);
    ASSERT_EQ(m.materials.size(), 2u);
    EXPECT_EQ(m.materials[size_t(m.triangleMaterial[0])].diffuse, Rgba8(255, 0, 0, 255));
    EXPECT_EQ(m.materials[size_t(m.triangleMaterial[2])].diffuse, Rgba8(0, 0, 255, 128));
    EXPECT_EQ(m.triangles[2], (std::array<uint32_t, 3>{0, 2, 3}));
}

TEST(MeshIo, ErrorsNameTheFileAndLine)
{
    test::TempDir dir;
    std::ofstream(dir.file("a.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
    EXPECT_NE(errorOf(dir.file("a.obj")).find("a.obj:4: vertex index 9 is out of range"), std::string::npos);
    std::ofstream(dir.file("b.obj")) << "v 0 0 0\nv 1 nan 0\n";
    EXPECT_NE(errorOf(dir.file("b.obj")).find("b.obj:2: y is not finite"), std::string::npos);
    std::ofstream(dir.file("c.obj")) << "# nothing\nv 0 0 0\n";
    EXPECT_NE(errorOf(dir.file("c.obj")).find("no triangles"), std::string::npos);
    std::ofstream(dir.file("d.off")) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n";
    EXPECT_NE(errorOf(dir.file("d.off")).find("d.off:6: vertex index 5 is out of range"), std::string::npos);
    std::ofstream(dir.file("e.ply")) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                        "end_header\n0 0 0\n1 0 0\n0 1 x\n3 0 1 2\n";
    EXPECT_NE(errorOf(dir.file("e.ply")).find("line 12: expected a number, got 'x'"), std::string::npos)
        << errorOf(dir.file("e.ply"));
    std::ofstream(dir.file("f.stl")) << "not an stl";
    EXPECT_NE(errorOf(dir.file("f.stl")).find("neither a binary STL"), std::string::npos);
    EXPECT_NE(errorOf(dir.file("missing.ply")).find("no such file"), std::string::npos);
}

TEST(MeshIo, BinaryPlyBothByteOrdersAndTruncation)
{
    test::TempDir dir;
    for (bool big : {false, true}) {
        const std::string path = dir.file(big ? "b.ply" : "l.ply");
        std::ofstream out(path, std::ios::binary);
        out << "ply\nformat " << (big ? "binary_big_endian" : "binary_little_endian")
            << " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
               "property uchar red\nproperty uchar green\nproperty uchar blue\n"
               "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
        auto put = [&](const void* p, size_t n) {
            char b[8];
            std::memcpy(b, p, n);
            if (big) std::reverse(b, b + n);
            out.write(b, std::streamsize(n));
        };
        const float v[3][3] = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
        for (const auto& p : v) {
            for (float c : p) put(&c, 4);
            const uint8_t rgb[3] = {10, 20, 30};
            out.write(reinterpret_cast<const char*>(rgb), 3);
        }
        const uint8_t n = 3;
        out.write(reinterpret_cast<const char*>(&n), 1);
        for (int32_t i : {0, 1, 2}) put(&i, 4);
        out.close();
        const Mesh m = loadMesh(path);
        ASSERT_EQ(m.triangles.size(), 1u);
        EXPECT_EQ(m.positions[2], DVec3(0, 3, 0));
        ASSERT_EQ(m.vertexColours.size(), 3u);
        EXPECT_EQ(m.vertexColours[1], Rgba8(10, 20, 30, 255));
        // Cut inside the face list.
        std::ifstream in(path, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(dir.file("cut.ply"), std::ios::binary) << bytes.substr(0, bytes.size() - 3);
        EXPECT_NE(errorOf(dir.file("cut.ply")).find("truncated"), std::string::npos);
    }
}

TEST(MeshIo, SharedMeshesLoad)
{
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh b = loadMesh(bunny); // face list named vertex_index
    EXPECT_EQ(b.triangles.size(), 69451u);
    EXPECT_EQ(b.positions.size(), 35947u);
    REQUIRE_SHARED(cube, "meshes/classic/libigl/cube.off");
    EXPECT_EQ(loadMesh(cube).triangles.size(), 12u);
    REQUIRE_SHARED(stl, "meshes/classic/trimesh/20mm-xyz-cube.stl");
    const Mesh s = loadMesh(stl);
    EXPECT_GE(s.triangles.size(), 12u);
    EXPECT_LT(s.positions.size(), s.triangles.size() * 3) << "STL vertices are welded";
}

// A box whose faces lie on half-integers of the index grid touches exactly the
// shell of voxels 2..12 on each axis: 11^3 - 9^3 voxels.
namespace {
/// A unit quad in z = 0 with texture coordinates (0,0)..(1,1), material `tex`.
void writeTexturedQuad(const test::TempDir& dir, const std::string& mapKd)
{
    std::ofstream(dir.file("quad.mtl")) << "newmtl tex\nKd 0.2 0.4 0.6\n" << mapKd << "\n";
    std::ofstream(dir.file("quad.obj")) << "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                           "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl tex\nf 1/1 2/2 3/3 4/4\n";
}
} // namespace

// map_Kd: each surface voxel takes the texel at its nearest surface point.
// A 4x4 texture of four 2x2 blocks (the file's top row is v = 1).
TEST(Voxelizer, TextureColoursFollowTheUvs)
{
    test::TempDir dir;
    Image tex(4, 4);
    const Vec4 red(1, 0, 0, 1), green(0, 1, 0, 1), blue(0, 0, 1, 1), white(1, 1, 1, 1);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) tex.at(x, y) = y < 2 ? (x < 2 ? red : green) : (x < 2 ? blue : white);
    tex.write(dir.file("checker.png"));
    writeTexturedQuad(dir, "map_Kd -s 1 1 1 checker.png");
    const Mesh m = loadMesh(dir.file("quad.obj"));
    EXPECT_TRUE(m.warnings.empty());
    ASSERT_EQ(m.triangleTexcoords.size(), 2u);
    ASSERT_TRUE(m.materials.at(0).texture);
    const GridPlacement grid = placeGrid(m, 32, 0.0, 0);
    std::map<std::pair<int, int>, Rgba8> byXY;
    for (const VoxelRecord& r : voxelizeSurface(m, grid)) byXY[{r.coord.x, r.coord.y}] = r.value;
    // Voxel columns near each block's centre (u, v = 0.25 / 0.75 of 32 voxels).
    EXPECT_EQ(byXY.at({8, 8}), Rgba8(0, 0, 255, 255)) << "bottom-left: the file's bottom rows";
    EXPECT_EQ(byXY.at({24, 8}), Rgba8(255, 255, 255, 255));
    EXPECT_EQ(byXY.at({8, 24}), Rgba8(255, 0, 0, 255)) << "top-left: the file's first rows";
    EXPECT_EQ(byXY.at({24, 24}), Rgba8(0, 255, 0, 255));
}

TEST(Voxelizer, MissingTextureWarnsAndKeepsKd)
{
    test::TempDir dir;
    writeTexturedQuad(dir, "map_Kd missing.png");
    const Mesh m = loadMesh(dir.file("quad.obj"));
    ASSERT_EQ(m.warnings.size(), 1u);
    EXPECT_NE(m.warnings[0].find("quad.mtl:3: texture 'missing.png' cannot be used"), std::string::npos)
        << m.warnings[0];
    EXPECT_NE(m.warnings[0].find("keeps its Kd colour"), std::string::npos);
    const GridPlacement grid = placeGrid(m, 16, 0.0, 0);
    for (const VoxelRecord& r : voxelizeSurface(m, grid)) ASSERT_EQ(r.value, Rgba8::fromFloat(0.2f, 0.4f, 0.6f, 1.0f));
}

TEST(Voxelizer, BoxSurfaceMatchesTheShellCount)
{
    test::TempDir dir;
    writeBoxObj(dir.file("box.obj"), DVec3(2.5), DVec3(12.5));
    const Mesh m = loadMesh(dir.file("box.obj"));
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(16, 16, 16);
    VoxelizeStats stats;
    const auto voxels = voxelizeSurface(m, g, &stats, 2);
    EXPECT_EQ(voxels.size(), size_t(11 * 11 * 11 - 9 * 9 * 9));
    for (const auto& v : voxels) {
        const bool onShell =
            v.coord.x == 2 || v.coord.x == 12 || v.coord.y == 2 || v.coord.y == 12 || v.coord.z == 2 || v.coord.z == 12;
        ASSERT_TRUE(onShell) << v.coord.x << "," << v.coord.y << "," << v.coord.z;
        ASSERT_EQ(v.value, kDefaultMeshColour);
    }
    EXPECT_EQ(stats.triangles, 12u);
}

// A face exactly on voxel boundaries touches the closed cubes on both sides.
TEST(Voxelizer, ClosedCubesOnBoundaries)
{
    test::TempDir dir;
    writeBoxObj(dir.file("box.obj"), DVec3(2.0), DVec3(6.0));
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(10, 10, 10);
    const auto voxels = voxelizeSurface(loadMesh(dir.file("box.obj")), g, nullptr, 1);
    // Faces at 2 and 6 touch voxels 1..6 on each axis: a shell two voxels thick.
    EXPECT_EQ(voxels.size(), size_t(6 * 6 * 6 - 2 * 2 * 2));
}

TEST(Voxelizer, NoSampledSurfacePointIsMissedOnTheBunny)
{
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh m = loadMesh(bunny);
    const GridPlacement g = placeGrid(m, 128);
    const auto voxels = voxelizeSurface(m, g, nullptr, 2);
    std::set<std::tuple<int, int, int>> have;
    for (const auto& v : voxels) have.insert({v.coord.x, v.coord.y, v.coord.z});
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t missing = 0, samples = 0;
    for (size_t t = 0; t < m.triangles.size(); t += 3) {
        const auto& tri = m.triangles[t];
        for (int s = 0; s < 8; ++s) {
            double a = u(rng), b = u(rng);
            if (a + b > 1.0) {
                a = 1.0 - a;
                b = 1.0 - b;
            }
            const DVec3 p = m.positions[tri[0]] * (1.0 - a - b) + m.positions[tri[1]] * a + m.positions[tri[2]] * b;
            const DVec3 i = g.xform.worldToIndex(p);
            ++samples;
            if (!have.count({int(std::floor(i.x)), int(std::floor(i.y)), int(std::floor(i.z))})) ++missing;
        }
    }
    EXPECT_EQ(missing, 0u) << "of " << samples << " samples";
    EXPECT_GT(voxels.size(), 40000u);
}

TEST(Voxelizer, ThreadCountDoesNotChangeTheVoxels)
{
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh m = loadMesh(bunny);
    const GridPlacement g = placeGrid(m, 96);
    const auto one = voxelizeSurface(m, g, nullptr, 1), two = voxelizeSurface(m, g, nullptr, 2);
    ASSERT_EQ(one.size(), two.size());
    for (size_t i = 0; i < one.size(); ++i) {
        ASSERT_EQ(one[i].coord, two[i].coord);
        ASSERT_EQ(one[i].value, two[i].value);
    }
}

TEST(Voxelizer, PlacementPadsAndCentres)
{
    test::TempDir dir;
    writeBoxObj(dir.file("box.obj"), DVec3(-1, 0, 0), DVec3(3, 1, 2));
    const Mesh m = loadMesh(dir.file("box.obj"));
    const GridPlacement g = placeGrid(m, 40, 0.0, 2);
    EXPECT_DOUBLE_EQ(g.xform.voxelSize(), 0.1);
    EXPECT_EQ(g.extent.dim(0), 44);
    EXPECT_EQ(g.extent.dim(1), 14);
    EXPECT_EQ(g.extent.dim(2), 24);
    EXPECT_NEAR(g.xform.origin().x, -1.2, 1e-9);
    EXPECT_THROW(placeGrid(m, 0), Error);
    EXPECT_THROW(placeGrid(m, 10, 1e-9), Error) << "absurd grid sizes are refused";
}

TEST(Voxelizer, EveryThingi10kMeshConvertsOrFailsClearly)
{
    REQUIRE_SHARED(root, "meshes/thingi10k");
    size_t converted = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
        if (!entry.is_regular_file() || !isMeshFile(entry.path().string())) continue;
        try {
            const Mesh m = loadMesh(entry.path().string());
            const auto voxels = voxelizeSurface(m, placeGrid(m, 32), nullptr, 2);
            EXPECT_GT(voxels.size(), 0u) << entry.path();
            ++converted;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(entry.path().filename().string()), std::string::npos) << e.what();
        }
    }
    EXPECT_GT(converted, 20u);
}

// chair_model.binvox was made by binvox from chair_model.obj.  Voxelizing the
// same mesh on the grid that file declares, both are surface voxelizations
// that can only disagree on voxels the surface barely touches; a placement
// error of even one voxel would drop the IoU of a one-voxel-thin surface far
// below 0.5.  Measured: 0.984, with every one of our voxels also in binvox's.
TEST(Voxelizer, AgreesWithBinvoxOnTheTrimeshChair)
{
    REQUIRE_SHARED(mesh, "meshes/classic/trimesh/chair_model.obj");
    REQUIRE_SHARED(grid, "binvox/trimesh_chair_model.binvox");
    const auto reference = BackendRegistry::global().open(grid);
    GridPlacement g;
    g.xform = reference->transform();
    g.extent = CoordBBox::fromDim(32, 32, 32);
    const auto ours = voxelizeSurface(loadMesh(mesh), g, nullptr, 2);
    size_t both = 0;
    for (const auto& v : ours) both += reference->getVoxel(v.coord).isEmpty() ? 0 : 1;
    const double iou = double(both) / double(ours.size() + reference->activeVoxelCount() - both);
    EXPECT_GE(iou, 0.95) << "IoU " << iou;
}

TEST(SolidVoxelizer, BoxInteriorIsExact)
{
    test::TempDir dir;
    writeBoxObj(dir.file("box.obj"), DVec3(2.3), DVec3(12.3));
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
    const double ball = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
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
