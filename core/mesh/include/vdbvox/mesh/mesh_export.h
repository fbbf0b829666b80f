// mesh/mesh_export.h — voxels back to polygons (the thesis's indirect
// rendering, SPEC 1.6.3): the exposed cube faces of every voxel and the cubes
// of a tree level's nodes.  mesh_io.h writes the result as OBJ or PLY.
//
// Runs on: host.  Pure functions of their inputs; safe from several threads.
// The isosurface (--smooth) lives with the OpenVDB backend (vdb_mesh.h),
// which owns the OpenVDB headers.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/mesh/mesh.h"

#include <string>

namespace vdbvox {

class Volume;

/// One quad (two triangles) per voxel face whose neighbour is empty, in world
/// units, with the voxel's colour on its four vertices.  Vertices are shared
/// between faces of the same colour, so a solid region is a closed,
/// consistently wound (outward) surface.
Mesh blockyMesh(const Volume& volume);

/// Closed cubes, one per non-empty cell of edge 2^level voxels on the grid
/// anchored at `origin` (index space), coloured with the mean colour of their
/// voxels: the nodes of an octree `level` levels above the leaves.
Mesh cellCubesMesh(const Volume& volume, const Coord& origin, int level);

} // namespace vdbvox
