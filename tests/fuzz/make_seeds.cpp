// make_seeds.cpp — the seed corpus of every fuzz target, written into a build
// folder: small valid files made by our own writers and hand-written
// variants of each format's features, plus the real third-party files of
// ../shared/data up to 64 KiB with the target's extension (copied into the
// build tree only; the repository never holds them).  Runs on: host.
//
// Usage: make_seeds OUT_DIR [SHARED_DATA_DIR]   (OUT_DIR/<target>/...)
#include "vdbvox/formats/binvox.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/formats/magicavoxel.h"
#include "vdbvox/mesh/mesh_export.h"
#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/vdb/vdb_volume.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

using namespace vdbvox;
namespace fs = std::filesystem;

namespace {

void text(const fs::path& dir, const std::string& name, const std::string& body)
{
    fs::create_directories(dir);
    std::ofstream(dir / name, std::ios::binary) << body;
}

} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: make_seeds OUT_DIR [SHARED_DATA_DIR]\n");
        return 2;
    }
    const fs::path out(argv[1]);
    registerOctreeBackend(BackendRegistry::global());
    registerDagBackend(BackendRegistry::global());

    // Volumes from our own writers.
    DenseVolume dense(CoordBBox::fromDim(12, 10, 8), Transform(0.25, DVec3(-1.5, -1.25, -1.0)));
    generateInto(dense, *makeShape("torus", parseShapeParams("major=0.8,minor=0.3")), Rgba8(200, 100, 50, 255));
    dense.setVoxel(Coord(0, 0, 0), Rgba8(1, 2, 3, 40));
    for (const char* t : {"vxd", "mxo", "svdag", "binvox", "vox", "obj", "ply", "off", "stl", "mtl", "scene", "vdb"})
        fs::create_directories(out / t);
    dense.save((out / "vxd" / "torus.vxd").string());
    const auto tree = convertVolume(dense, *BackendRegistry::global().byName("octree"));
    tree->save((out / "mxo" / "torus.mxo").string());
    convertVolume(*tree, *BackendRegistry::global().byName("dag"))->save((out / "svdag" / "torus.svdag").string());
    // A multicoloured one: local and direct colour blocks.
    DenseVolume speckled(CoordBBox::fromDim(16, 16, 16), Transform(0.125, DVec3(-1.0)));
    for (int i = 0; i < 700; ++i)
        speckled.setVoxel(Coord((i * 7) % 16, (i * 5) % 13, (i * 3) % 11), Rgba8(uint8_t(i), uint8_t(i / 3), 9, 255));
    convertVolume(speckled, *BackendRegistry::global().byName("dag"))
        ->save((out / "svdag" / "speckled.svdag").string());
    writeBinvox(dense, (out / "binvox" / "torus.binvox").string());
    writeMagicaVoxel(dense, (out / "vox" / "torus.vox").string());
    registerVdbBackend(BackendRegistry::global());
    convertVolume(dense, *BackendRegistry::global().byName("vdb"))->save((out / "vdb" / "torus.vdb").string());
    // Stored normals with contours (the VXNORMCT section, the .vdb normal
    // and normal_contour grids): a tetrahedron voxelized with its normals.
    {
        Mesh tet;
        tet.positions = {DVec3(0, 0, 0), DVec3(1, 0, 0), DVec3(0, 1, 0), DVec3(0, 0, 1)};
        tet.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
        const GridPlacement grid = placeGrid(tet, 10);
        DenseVolume shell(grid.extent, grid.xform);
        std::vector<NormalRecord> normals;
        voxelizeSurfaceInto(shell, tet, grid, nullptr, 1, SurfaceMode::Conservative, &normals);
        shell.setNormals(NormalField::build(normals));
        shell.save((out / "vxd" / "normals.vxd").string());
        const auto shellTree = convertVolume(shell, *BackendRegistry::global().byName("octree"));
        shellTree->save((out / "mxo" / "normals.mxo").string());
        convertVolume(shell, *BackendRegistry::global().byName("dag"))
            ->save((out / "svdag" / "normals.svdag").string());
        convertVolume(shell, *BackendRegistry::global().byName("vdb"))->save((out / "vdb" / "normals.vdb").string());
    }
    const Mesh blocky = blockyMesh(dense);
    writeMesh(blocky, (out / "obj" / "blocky.obj").string());
    writeMesh(blocky, (out / "ply" / "blocky-binary.ply").string());

    // Hand-written format features.
    text(out / "obj", "features.obj",
         "# comment\nmtllib missing.mtl\nv 0 0 0\nv 1 0 0 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
         "usemtl red\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\ng part \\\n continued\nf 1//1 3//1 4//1\n");
    text(out / "mtl", "materials.mtl", "newmtl a\nKd 1 0 0\nd 0.5\nmap_Kd tex.png\nnewmtl b\nKd 0.1 0.2 0.3\n");
    text(out / "ply", "ascii.ply",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n");
    text(out / "off", "tet.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n");
    text(out / "off", "colour.off", "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n");
    text(out / "stl", "ascii.stl",
         "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 "
         "0\nendloop\nendfacet\nendsolid t\n");
    {
        std::string bin(80, ' ');
        const uint32_t n = 1;
        bin.append(reinterpret_cast<const char*>(&n), 4);
        const float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
        bin.append(reinterpret_cast<const char*>(tri), sizeof tri);
        bin.append(2, '\0');
        text(out / "stl", "binary.stl", bin);
    }
    text(out / "scene", "layers.json",
         "{\"resolution\": 16, \"shapes\": [{\"shape\": \"sphere\", \"radius\": 0.7, \"palette\": \"terrain\", \"by\": "
         "\"y\"},"
         "{\"shape\": \"box\", \"half_size\": [0.2, 0.9, 0.2], \"op\": \"difference\"},"
         "{\"group\": [{\"shape\": \"torus\", \"color\": \"#102030\"}, {\"shape\": \"menger\", \"op\": "
         "\"intersection\"}],"
         " \"translate\": [0.1, 0, 0]}]}");
    text(out / "scene", "palette.json",
         "// comment\n{\"color\": [1, 2, 3], \"shapes\": [{\"shape\": \"noise\", \"octaves\": 2, \"palette\": "
         "[\"#000000\", [255, 0, 0, 128]],"
         " \"by\": \"density\", \"range\": [0, 0.1]}, {\"shape\": \"gyroid\"}, {\"shape\": \"scatter\", \"fill\": "
         "0.1}]}");

    // Real files, small enough to mutate quickly.
    if (argc > 2 && fs::is_directory(argv[2])) {
        const std::map<std::string, std::string> byExtension = {
            {".obj", "obj"},       {".mtl", "mtl"}, {".ply", "ply"}, {".off", "off"}, {".stl", "stl"},
            {".binvox", "binvox"}, {".vox", "vox"}, {".mxo", "mxo"}, {".vxd", "vxd"}, {".vdb", "vdb"}};
        std::map<std::string, int> taken;
        for (const auto& e : fs::recursive_directory_iterator(argv[2])) {
            if (!e.is_regular_file() || e.file_size() > 64 * 1024) continue;
            std::string ext = e.path().extension().string();
            for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
            const auto it = byExtension.find(ext);
            if (it == byExtension.end() || taken[it->second]++ >= 40) continue;
            fs::copy_file(e.path(), out / it->second / ("shared-" + std::to_string(taken[it->second]) + ext),
                          fs::copy_options::overwrite_existing);
        }
    }
    std::printf("make_seeds: wrote the seed corpora under %s\n", out.string().c_str());
    return 0;
}
