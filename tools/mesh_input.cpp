// mesh_input.cpp — mesh files voxelized for the tool's commands (host).
#include "mesh_input.h"
#include "cli_util.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/volume/volume.h"

#include <cstdio>

namespace vdbvox::cli {

/// A mesh input: load, place the grid, voxelize the surface, build the target.
std::unique_ptr<Volume> voxelizeMeshFile(const std::string& path, const MeshVoxelizeOptions& o,
                                         const BackendEntry& target, Statistics& stages)
{
    Stopwatch sw;
    const Mesh mesh = loadMesh(path);
    stages.add("load_ms", sw.milliseconds());
    for (const std::string& w : mesh.warnings) std::fprintf(stderr, "vdbvox: warning: %s\n", w.c_str());
    GridPlacement grid;
    try {
        grid = placeGrid(mesh, o.res, o.voxelSize, o.padding);
    } catch (const UsageError&) {
        throw;
    } catch (const Error& e) {
        throw Error(path + ": " + e.what());
    }
    // Surface voxels scale with the grid's area; 16 B each while staged.
    const double area = double(grid.extent.dim(0)) * double(grid.extent.dim(1)) +
                        double(grid.extent.dim(1)) * double(grid.extent.dim(2)) +
                        double(grid.extent.dim(0)) * double(grid.extent.dim(2));
    memoryBudget(o.maxMemory)
        .require(uint64_t(area * 2.0 * 48.0) + target.estimateBytes(grid.extent, uint64_t(area * 2.0)),
                 detail::concat(path, ": voxelizing at ", grid.extent.dim(0), "x", grid.extent.dim(1), "x",
                                grid.extent.dim(2)));
    VoxelizeStats vs;
    if (o.solid && o.thin) throw UsageError("--thin is a surface mode; --solid fills the interior: choose one");
    std::vector<VoxelRecord> voxels;
    try {
        voxels = o.solid ? voxelizeSolid(mesh, grid, &vs, o.threads)
                         : voxelizeSurface(mesh, grid, &vs, o.threads,
                                           o.thin ? SurfaceMode::Thin : SurfaceMode::Conservative);
    } catch (const Interrupted&) {
        throw;
    } catch (const Error& e) {
        throw Error(path + ": " + e.what());
    }
    if (vs.zeroAreaTriangles > 0)
        std::fprintf(stderr,
                     "vdbvox: warning: %s: %llu of %llu triangles have no area at a voxel of %g (slivers, or "
                     "points on one line) and were left out\n",
                     path.c_str(), static_cast<unsigned long long>(vs.zeroAreaTriangles),
                     static_cast<unsigned long long>(vs.triangles), grid.xform.voxelSize());
    if (voxels.empty())
        throw Error(path + detail::concat(": voxelizing at ", grid.extent.dim(0), "x", grid.extent.dim(1), "x",
                                          grid.extent.dim(2), " gave no voxels (",
                                          vs.zeroAreaTriangles == vs.triangles
                                              ? "every triangle has no area at this voxel size"
                                              : "no triangle reaches a voxel",
                                          "); nothing was written"));
    stages.add("voxelize_ms", vs.milliseconds);
    stages.add("triangles", vs.triangles);
    stages.add("skipped_degenerate_triangles", mesh.skippedTriangles + vs.zeroAreaTriangles);
    stages.add("candidate_tests", vs.candidateTests);
    sw.restart();
    auto volume = storageBackend(target).create(grid.extent, grid.xform);
    volume->insertBatch(voxels.data(), voxels.size());
    volume->activeVoxelCount(); // completes deferred builds inside the timing
    stages.add("build_ms", sw.milliseconds());
    return volume;
}

} // namespace vdbvox::cli
