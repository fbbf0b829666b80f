// bench_meshes.cpp — experiment E5: memory per backend (bytes per active
// voxel) for surface and solid voxelizations of several real meshes at one
// resolution, the dense baseline's fixed cost beside them.  Solid rows only
// for closed meshes (the others are refused, as `convert --solid` does).
// Every backend must hold exactly the voxelizer's voxels (checked).
// Runs on: host.   Usage: bench_meshes DATA_DIR [--quick]
#include "bench_util.h"

#include "backends.h"

#include "vdbvox/mesh.h"
#include "vdbvox/registry.h"
#include "vdbvox/voxelizer.h"

#include <cstdio>
#include <filesystem>
#include <memory>

using namespace vdbvox;

int main(int argc, char** argv)
{
    registerAllBackends();
    if (argc < 2 || argv[1][0] == '-') {
        std::fprintf(stderr, "usage: bench_meshes DATA_DIR [--quick]\n");
        return 2;
    }
    const bool quick = bench::quickPreset(argc, argv);
    const int res = quick ? 64 : 512;
    const std::string dir = std::string(argv[1]) + "/meshes/stanford/";
    const std::vector<std::pair<std::string, std::string>> meshes = {
        {"bunny", "bunny/bun_zipper.ply"},        {"armadillo", "armadillo/libigl_armadillo.obj"},
        {"dragon", "dragon/scivi_dragon.obj"},    {"lucy", "lucy/vtkdata_lucy.ply"},
        {"buddha", "happy_buddha/scivi_buddha.obj"}};
    bench::printMachine();
    std::printf("resolution %d along the longest axis; bytes of the voxel structure (memoryBytes) per active voxel\n\n", res);
    std::printf("%-10s %-8s %10s %12s %12s %9s %12s %9s %12s\n", "mesh", "mode", "triangles", "voxels", "octree", "B/voxel",
                "vdb", "B/voxel", "dense");
    int measured = 0;
    for (const auto& [name, rel] : meshes) {
        const std::string path = dir + rel;
        if (!std::filesystem::exists(path)) {
            std::printf("%-10s skipped: %s is not present\n", name.c_str(), path.c_str());
            continue;
        }
        const Mesh mesh = loadMesh(path);
        const GridPlacement grid = placeGrid(mesh, res);
        const bool closed = checkClosedMesh(mesh).problem().empty();
        for (const bool solid : {false, true}) {
            if (solid && !closed) {
                std::printf("%-10s %-8s %10zu   (not closed: %s)\n", name.c_str(), "solid", mesh.triangles.size(),
                            checkClosedMesh(mesh).problem().c_str());
                continue;
            }
            const std::vector<VoxelRecord> voxels = solid ? voxelizeSolid(mesh, grid) : voxelizeSurface(mesh, grid);
            uint64_t bytes[2] = {0, 0};
            const char* names[2] = {"octree", "vdb"};
            for (int b = 0; b < 2; ++b) {
                auto v = BackendRegistry::global().require(names[b]).create(grid.extent, grid.xform);
                v->insertBatch(voxels.data(), voxels.size());
                bench::require(v->activeVoxelCount() == voxels.size(), std::string(names[b]) + " lost voxels of " + name);
                bytes[b] = v->memoryBytes();
            }
            const double n = double(voxels.size());
            std::printf("%-10s %-8s %10zu %12zu %12s %9.2f %12s %9.2f %12s\n", name.c_str(), solid ? "solid" : "surface",
                        mesh.triangles.size(), voxels.size(), formatBytes(bytes[0]).c_str(), double(bytes[0]) / n,
                        formatBytes(bytes[1]).c_str(), double(bytes[1]) / n,
                        formatBytes(uint64_t(grid.extent.volume()) * 4).c_str());
            ++measured;
        }
    }
    if (measured == 0) std::printf("bench_meshes: skipped: no mesh of ../shared/data is present\n");
    return 0;
}
