// vdb_mesh.h — a smooth isosurface of any volume's occupancy through
// OpenVDB's volumeToMesh (vdbvox convert X Y.obj --smooth).
//
// Runs on: host.  The OpenVDB headers stay in vdb_mesh.cpp.
#pragma once

#include "vdbvox/mesh/mesh.h"

namespace vdbvox {

class Volume;

/// The isosurface of the occupancy after a Gaussian blur of `smoothing`
/// voxels (0 = none), half way between its deepest inside value and empty
/// (for a solid: half way between occupied and empty voxel centres; a
/// one-voxel shell, blurred shallower, still gets a closed surface on each
/// side), in world units, wound outward, with each vertex coloured by its
/// nearest voxel.  `adaptivity` 0..1 lets OpenVDB merge flat regions into
/// fewer polygons.  Empty for a volume without voxels.
Mesh isosurfaceMesh(const Volume& volume, int smoothing = 1, double adaptivity = 0.0);

} // namespace vdbvox
