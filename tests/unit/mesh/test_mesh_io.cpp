// test_mesh_io.cpp — the mesh readers: polygons, materials, binary PLY in both
// byte orders, located errors, and every shared mesh loading.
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

// OFF lets a face carry its colour after the vertex indices: integers 0..255
// or decimals 0..1, with or without alpha.  Each becomes a flat material, and
// the voxels of that face take it.
TEST(MeshIo, OffFaceColoursAreReadAndVoxelized)
{
    test::TempDir dir;
    std::ofstream(dir.file("c.off")) << "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n"
                                        "4 0 1 2 3 255 0 0\n"       // a red quad, bytes
                                        "3 0 1 4 0.0 0.5 1.0 1.0\n" // decimals with alpha
                                        "3 0 3 4\n";                // no colour
    const Mesh m = loadMesh(dir.file("c.off"));
    ASSERT_EQ(m.triangles.size(), 4u);
    ASSERT_EQ(m.materials.size(), 2u);
    EXPECT_EQ(m.materials[size_t(m.triangleMaterial[0])].diffuse, Rgba8(255, 0, 0, 255));
    EXPECT_EQ(m.triangleMaterial[1], m.triangleMaterial[0]) << "both halves of the quad";
    EXPECT_EQ(m.materials[size_t(m.triangleMaterial[2])].diffuse, Rgba8(0, 128, 255, 255));
    EXPECT_EQ(m.triangleMaterial[3], -1);

    // The z = 0 quad's voxels are red, the y = 0 triangle's above it blue-ish.
    const GridPlacement grid = placeGrid(m, 10, 0.0, 0);
    std::map<uint32_t, int> colours;
    for (const VoxelRecord& v : voxelizeSurface(m, grid, nullptr, 1, SurfaceMode::Thin)) ++colours[v.value.packed()];
    EXPECT_GT(colours[Rgba8(255, 0, 0, 255).packed()], 20);
    EXPECT_GT(colours[Rgba8(0, 128, 255, 255).packed()], 5);

    std::ofstream(dir.file("bad.off")) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 300 0 0\n";
    EXPECT_NE(errorOf(dir.file("bad.off")).find("bad.off:6: face colour component 300 is outside 0..255"),
              std::string::npos)
        << errorOf(dir.file("bad.off"));
    std::ofstream(dir.file("extra.off")) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 2\n";
    EXPECT_NE(errorOf(dir.file("extra.off")).find("takes a colour (r g b [a]), got 2 more values"), std::string::npos);
}

TEST(MeshIo, ErrorsNameTheFileAndLine)
{
    test::TempDir dir;
    std::ofstream(dir.file("a.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
    EXPECT_NE(errorOf(dir.file("a.obj")).find("a.obj:4: vertex index 9 is out of range"), std::string::npos);
    std::ofstream(dir.file("b.obj")) << "v 0 0 0\nv 1 nan 0\n";
    EXPECT_NE(errorOf(dir.file("b.obj")).find("b.obj:2: y is not finite"), std::string::npos);
    std::ofstream(dir.file("c.obj")) << "# nothing\n";
    EXPECT_NE(errorOf(dir.file("c.obj")).find("c.obj: the mesh has no triangles and no points"), std::string::npos);
    std::ofstream(dir.file("cloud.obj")) << "v 0 0 0\nv 1 0 0\n"; // vertices without faces: a point cloud
    EXPECT_TRUE(loadMesh(dir.file("cloud.obj")).isPointCloud());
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
