// mesh/solid_voxelizer.h — the interior of a closed mesh as voxels.
//
// Runs on: host.  voxelizeSolid() is thread-safe (it only reads the mesh).
// Its one source file is the only code of the mesh concern that uses CGAL
// (compiled as its own object library: CGAL's -frounding-math stays out of
// the rest).
#pragma once

#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/voxelizer.h"

#include <vector>

namespace vdbvox {

/// Interior voxels of a closed mesh: every voxel whose centre is inside, by
/// even-odd parity of the surface crossings of the vertical line through each
/// column of voxel centres.  A centre exactly on a projected edge or vertex is
/// assigned by a top-left rule decided with CGAL's exact orientation
/// predicate, so every crossing counts exactly once and the fill is right for
/// either winding.  The voxel colour is the colour of the surface crossing
/// below it.  Throws vdbvox::Error naming what is wrong for meshes that do not
/// bound a volume (checkClosedMesh).
std::vector<VoxelRecord> voxelizeSolid(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                                       int threads = 0);

} // namespace vdbvox
