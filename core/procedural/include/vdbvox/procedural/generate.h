// procedural/generate.h — procedural shapes and scenes voxelized into any backend.
//
// Runs on: host.  Parallel over x-slabs with TBB; the slabs are inserted in
// x order, so the result does not depend on the thread count.  A voxel is
// set when the shape's (or scene's) signed distance at the voxel's centre is
// <= 0.  Only the shape's world bounds are evaluated and no dense
// intermediate is built: the sparse backends receive exactly the voxels that
// are set.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/voxel.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/shapes.h"

#include <cstdint>

namespace vdbvox {

class Transform;
class Volume;
struct MemoryBudget;

struct GenerateStats {
    uint64_t voxelsSet = 0;
    /// Centres whose distance was asked: fewer than the bound's voxels
    /// where the scene bounds distance (generate.cpp).
    uint64_t voxelsEvaluated = 0;
    double milliseconds = 0.0;
};

/// Sets every voxel of `volume.extent()` whose centre is inside `shape` to
/// `colour` (alpha 0 erases them: CSG difference).  Only voxels inside the
/// shape's world bounds are evaluated.
GenerateStats generateInto(Volume& volume, const Shape& shape, Rgba8 colour, int threads = 0);

/// Upper estimate of the voxels `shape` sets in a grid with `xform` (its bounding box).
uint64_t estimateShapeVoxels(const Shape& shape, const class Transform& xform, int res);

/// Sets every voxel of `volume.extent()` whose centre is inside `scene` to the
/// scene's colour there; with `erase`, clears them instead.  Parallel over
/// x-slabs, inserted in order (the result does not depend on `threads`); only
/// the scene's world bounds are evaluated and no dense intermediate is built.
/// With a `budget`, the volume's memory is checked after every chunk of slabs
/// and the work stops with an Error naming how far it got once it is over:
/// what a sparse result will hold is known only as it is built.
GenerateStats generateInto(Volume& volume, const SceneNode& scene, int threads = 0, bool erase = false,
                           const MemoryBudget* budget = nullptr);
/// Stores normals for the surface voxels of `volume` (active voxels with an
/// empty face neighbour by the scene's sign) from the scene's implicit
/// function: its gradient by central differences at the voxel centre, a
/// tenth of a voxel wide.  Interior voxels get none, so uniform cells still
/// merge.  Returns how many voxels got one.
uint64_t storeSceneNormals(Volume& volume, const SceneNode& scene, int threads = 0);
/// Upper estimate of the voxels `scene` sets (the voxels of its bounding box).
uint64_t estimateSceneVoxels(const SceneNode& scene, const Transform& xform, const CoordBBox& extent);
/// The most generateInto stages at once (a chunk of slabs, every voxel set),
/// besides what the volume itself holds.
uint64_t generateStagingBytes(const SceneNode& scene, const Transform& xform, const CoordBBox& extent, int threads = 0);

} // namespace vdbvox
