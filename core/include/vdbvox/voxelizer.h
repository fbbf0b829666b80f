// voxelizer.h — conservative surface voxelization of triangle meshes (the
// thesis's Voxelizer, section 3.11), parallel and deterministic.
//
// Runs on: host.  voxelizeSurface() is thread-safe (it only reads the mesh).
// Every voxel whose closed cube touches a triangle is set (26-separating, so
// no detail is lost): candidates come from each triangle's bounding box, and
// each candidate is kept by a separating-axis triangle/box overlap test
// (Akenine-Möller 2001: the box axes, the triangle's plane, and the nine
// edge-by-axis cross products).  Triangles are processed in parallel in fixed
// chunks; where several triangles set one voxel, the lowest triangle index
// gives its colour, so the result does not depend on the thread count.
#pragma once

#include "vdbvox/coord.h"
#include "vdbvox/mesh.h"
#include "vdbvox/transform.h"
#include "vdbvox/volume.h"

#include <cstdint>
#include <vector>

namespace vdbvox {

struct GridPlacement {
    Transform xform;
    CoordBBox extent; ///< index box of the grid, padding included
};

/// The grid for a mesh: `resolution` voxels along the mesh's longest axis
/// (or cubes of `voxelSize` when it is > 0), `padding` empty voxels around.
/// Throws for meshes with a zero extent along every axis or absurd sizes.
GridPlacement placeGrid(const Mesh& mesh, int resolution, double voxelSize = 0.0, int padding = 1);

struct VoxelizeStats {
    uint64_t triangles = 0;
    uint64_t zeroAreaTriangles = 0; ///< skipped: no area to voxelize
    uint64_t candidateTests = 0;
    uint64_t voxels = 0;
    double milliseconds = 0.0;
};

/// Surface voxels of `mesh` in `placement`, sorted by Coord, one per voxel.
/// Colour: the triangle's material, else its vertex colours at the point of
/// the triangle nearest the voxel centre, else kDefaultMeshColour.
std::vector<VoxelRecord> voxelizeSurface(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                                         int threads = 0);

} // namespace vdbvox
