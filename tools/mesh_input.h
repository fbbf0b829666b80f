// mesh_input.h — a mesh file voxelized into a backend: the step `convert`
// and `animate` share for mesh input, with its flags, its memory check and
// its messages.  Runs on: host, in the vdbvox executable only.
#pragma once

#include "vdbvox/base/statistics.h"
#include "vdbvox/volume/registry.h"

#include <memory>
#include <string>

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
    std::string maxMemory;
};

/// Loads `path`, places the grid, voxelizes (surface or solid) and builds
/// `target`; load/voxelize/build timings go to `stages`.  Errors name the
/// file; a voxelization that gives no voxels is an error.
std::unique_ptr<Volume> voxelizeMeshFile(const std::string& path, const MeshVoxelizeOptions& options,
                                         const BackendEntry& target, Statistics& stages);

} // namespace vdbvox::cli
