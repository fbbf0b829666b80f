// mesh_input.h — a mesh voxelized into a backend: the step `convert`,
// `animate` and the Python module's voxelize() share, with its options, its
// memory check and its messages.  Runs on: host, in the front ends
// (the vdbvox executable and the Python module).
#pragma once

#include "vdbvox/base/statistics.h"
#include "vdbvox/volume/registry.h"

#include <memory>
#include <string>

namespace vdbvox {
struct Mesh;
}

namespace vdbvox::cli {

/// How a mesh input is voxelized (--res, --voxel-size, --padding, --solid,
/// --thin, --threads, --max-memory).
struct MeshVoxelizeOptions {
    int res = 256;          ///< voxels along the longest axis, the padding included
    double voxelSize = 0.0; ///< instead of res when > 0
    int padding = 1;
    int threads = 0;
    /// "" = surface; "auto", "exact" or "winding" (--solid[=METHOD]).
    std::string solid;
    bool thin = false;
    /// --store-normals: keep each surface voxel's normal (the area-weighted
    /// normal of its triangles) for --normals stored.
    bool storeNormals = false;
    /// --stream: voxelize the surface slab by slab into the backend even
    /// when the one-pass staging would fit the memory limit (it streams by
    /// itself when it would not).
    bool stream = false;
    std::string maxMemory;
};

/// Places the grid around `mesh`, voxelizes it (surface or solid) and builds
/// `target`; voxelize/build timings go to `stages`.  Errors and warnings
/// (stderr) begin with `label` (the file name, or what the caller calls the
/// mesh); a voxelization that gives no voxels is an error.
std::unique_ptr<Volume> voxelizeMesh(const Mesh& mesh, const std::string& label, const MeshVoxelizeOptions& options,
                                     const BackendEntry& target, Statistics& stages);

/// Loads `path` (load_ms goes to `stages`), then voxelizeMesh.
std::unique_ptr<Volume> voxelizeMeshFile(const std::string& path, const MeshVoxelizeOptions& options,
                                         const BackendEntry& target, Statistics& stages);

} // namespace vdbvox::cli
