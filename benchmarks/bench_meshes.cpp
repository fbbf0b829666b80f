// bench_meshes.cpp — experiment E5: memory per backend (bytes per active
// voxel) for surface and solid voxelizations of several real meshes at one
// resolution, the dense baseline's fixed cost beside them, and the voxelize
// time of each (2 threads, median of 3; the solid armadillo row is the
// voxelization issue's 200 ms target).  Solid rows by the exact path, so only
// for closed meshes (the others are refused, as `convert --solid=exact`
// does; bench_winding measures the winding path on open ones).
// Every backend must hold exactly the voxelizer's voxels (checked).
// Runs on: host.   Usage: bench_meshes DATA_DIR [--quick]
#include "bench_results.h"

#include "backends.h"

#include "vdbvox/mesh/mesh.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/solid_voxelizer.h"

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
    bench::Results results("bench_meshes", argc, argv);
    const bool quick = results.quick();
    const int res = quick ? 64 : 512, reps = quick ? 1 : 3, threads = 2;
    const std::string dir = std::string(argv[1]) + "/meshes/stanford/";
    const std::vector<std::pair<std::string, std::string>> meshes = {{"bunny", "bunny/bun_zipper.ply"},
                                                                     {"armadillo", "armadillo/libigl_armadillo.obj"},
                                                                     {"dragon", "dragon/scivi_dragon.obj"},
                                                                     {"lucy", "lucy/vtkdata_lucy.ply"},
                                                                     {"buddha", "happy_buddha/scivi_buddha.obj"}};
    std::printf("resolution %d along the longest axis; bytes of the voxel structure (memoryBytes) per active voxel\n",
                res);
    results.setting("resolution", (long long)res);
    results.setting("threads", (long long)threads);
    results.setting("repetitions", (long long)reps);
    bench::Table& table = results.table(
        "meshes", "per mesh and mode: voxels, voxelize time, bytes per voxel per backend (dense: its fixed array)",
        {"mesh", "mode", "triangles", "voxels", "voxelize_ms", "octree_bytes", "octree_bytes_per_voxel", "vdb_bytes",
         "vdb_bytes_per_voxel", "dense_bytes", "note"});
    int measured = 0;
    for (const auto& [name, rel] : meshes) {
        const std::string path = dir + rel;
        if (!std::filesystem::exists(path)) {
            results.skipped(name, path + " is not present");
            continue;
        }
        const Mesh mesh = loadMesh(path);
        const GridPlacement grid = placeGrid(mesh, res);
        const bool closed = checkClosedMesh(mesh).problem().empty();
        for (const bool solid : {false, true}) {
            if (solid && !closed) {
                table.row({name,
                           std::string("solid"),
                           (long long)mesh.triangles.size(),
                           {},
                           {},
                           {},
                           {},
                           {},
                           {},
                           {},
                           "not closed: " + checkClosedMesh(mesh).problem()});
                continue;
            }
            VoxelRecords voxels;
            const bench::Timing vox = bench::measure(
                [&] {
                    voxels = solid ? voxelizeSolid(mesh, grid, nullptr, threads)
                                   : voxelizeSurface(mesh, grid, nullptr, threads);
                },
                reps > 1 ? 1 : 0, reps);
            uint64_t bytes[2] = {0, 0};
            const char* names[2] = {"octree", "vdb"};
            for (int b = 0; b < 2; ++b) {
                auto v = BackendRegistry::global().require(names[b]).create(grid.extent, grid.xform);
                v->insertBatch(voxels.data(), voxels.size());
                bench::require(v->activeVoxelCount() == voxels.size(),
                               std::string(names[b]) + " lost voxels of " + name);
                bytes[b] = v->memoryBytes();
            }
            const double n = double(voxels.size());
            table.row({name,
                       std::string(solid ? "solid" : "surface"),
                       (long long)mesh.triangles.size(),
                       (long long)voxels.size(),
                       vox.medianMs,
                       (long long)bytes[0],
                       double(bytes[0]) / n,
                       (long long)bytes[1],
                       double(bytes[1]) / n,
                       (long long)(uint64_t(grid.extent.volume()) * 4),
                       {}});
            ++measured;
        }
    }
    if (measured == 0) std::printf("bench_meshes: skipped: no mesh of ../shared/data is present\n");
    return results.finish();
}
