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

#include "vdbvox/base/coord.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/volume/volume.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbvox {

struct GridPlacement {
    Transform xform;
    CoordBBox extent; ///< index box of the grid, padding included
};

/// The grid for a mesh: exactly `resolution` voxels along the longest axis,
/// the `padding` empty voxels on each side included (or cubes of `voxelSize`
/// when it is > 0, padding added around).  The surface keeps 1/1024 voxel of
/// clearance from the padding, so the padding stays empty: with padding 1
/// the voxels' bounds run from 1 to extent - 2.  Throws for meshes with no
/// extent, a resolution that leaves no room inside the padding, or absurd
/// sizes.
GridPlacement placeGrid(const Mesh& mesh, int resolution, double voxelSize = 0.0, int padding = 1);

struct VoxelizeStats {
    uint64_t triangles = 0;
    uint64_t zeroAreaTriangles = 0; ///< skipped: no area to voxelize
    uint64_t candidateTests = 0;
    uint64_t voxels = 0;
    double milliseconds = 0.0;
};

/// Which voxels a triangle sets (Schwarz & Seidel 2010's two classes).
enum class SurfaceMode {
    /// Every voxel whose closed box touches the triangle: 26-separating (no
    /// path of face-, edge- or corner-neighbours slips through), the thickest.
    Conservative,
    /// The plane crosses the voxel's centre segment along the normal's
    /// dominant axis and, in all three axis projections, the triangle meets
    /// the voxel's inscribed diamond: 6-separating (no path of face
    /// neighbours slips through), about one voxel thick.
    Thin,
};

/// Surface voxels of `mesh` in `placement`, sorted by Coord, one per voxel.
/// Colour: the triangle's texture at the point nearest the voxel centre
/// (map_Kd with texture coordinates), else its material's Kd, else its vertex
/// colours at that point, else kDefaultMeshColour.
/// `normals` (optional): each voxel's normal, the area-weighted mean of the
/// normals of every triangle that set it (the triangles' own winding; where
/// they cancel out, the voxel gets none), in the order of the records.
VoxelRecords voxelizeSurface(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                             int threads = 0, SurfaceMode mode = SurfaceMode::Conservative,
                             std::vector<NormalRecord>* normals = nullptr);

/// The same for a part of a grid (placement.extent inside the grid that
/// starts at the origin) and, when `subset` is given, only its triangles (in
/// ascending order: it must hold every triangle that touches the part for
/// the result to equal the whole grid's voxels there).
VoxelRecords voxelizeSurfaceOf(const Mesh& mesh, const std::vector<uint32_t>* subset, const GridPlacement& placement,
                               VoxelizeStats* stats = nullptr, int threads = 0,
                               SurfaceMode mode = SurfaceMode::Conservative,
                               std::vector<NormalRecord>* normals = nullptr);

/// The same voxels streamed into `volume` (whose extent holds `placement`'s):
/// the grid is cut into slabs along x of about `slabVoxels` surface voxels
/// each (estimated from the grid's faces), every slab is voxelized alone and
/// inserted before the next, so the staging is one slab's hits, not the
/// whole model's.  A voxel's hits and its winning triangle do not depend on
/// other voxels, so the volume ends exactly as after
/// insertBatch(voxelizeSurface(...)) (tested for several slab sizes).
/// `normals` (optional) receives every slab's normals, in slab order.
/// Returns the number of surface voxels inserted.
uint64_t voxelizeSurfaceInto(Volume& volume, const Mesh& mesh, const GridPlacement& placement,
                             VoxelizeStats* stats = nullptr, int threads = 0,
                             SurfaceMode mode = SurfaceMode::Conservative, std::vector<NormalRecord>* normals = nullptr,
                             uint64_t slabVoxels = uint64_t(1) << 23);

/// A grid's triangles binned into cubes of `edge` voxels (the grid's corner
/// at the origin), for voxelizing a big surface chunk by chunk
/// (OctreeVolume::buildByChunks): each cube lists, in ascending order, every
/// triangle whose closed box touches it, so voxelize(box) of a box inside one
/// cube gives exactly the whole grid's surface voxels there.  Holds a
/// reference to the mesh, which must outlive it.
class SurfaceChunks {
public:
    SurfaceChunks(const Mesh& mesh, const GridPlacement& placement, int64_t edge);
    /// The surface voxels inside `box`, which must lie inside one cube (and,
    /// with `normals`, their area-weighted normals, as voxelizeSurface).
    VoxelRecords voxelize(const CoordBBox& box, int threads, SurfaceMode mode, VoxelizeStats* stats = nullptr,
                          std::vector<NormalRecord>* normals = nullptr) const;
    /// Triangles with no area at this voxel size (never binned).
    uint64_t zeroAreaTriangles() const { return mZeroArea; }

private:
    const Mesh& mMesh;
    GridPlacement mPlacement;
    int64_t mEdge;
    int64_t mPerAxis[3];
    std::vector<std::vector<uint32_t>> mBins; ///< index (x * ny + y) * nz + z of the cube
    uint64_t mZeroArea = 0;
};

} // namespace vdbvox
