// volume.h — the host layer of the volume interface, implemented by every backend.
//
// Runs on: host.  Coarse, virtual calls only; per-sample work goes through the
// view returned by view() (see views/volume_view.h).
// Thread safety: const methods may be called concurrently; a mutating method
// must not run concurrently with any other call on the same volume.
//
// Semantics every backend shares (checked by the conformance suite):
//  - a voxel is active iff its alpha is non-zero; setVoxel with alpha 0 erases;
//  - bounds() is the tight inclusive box of the active voxels (empty box if none);
//  - forEachActive visits every active voxel exactly once, in the backend's own
//    order (dense: memory order, x fastest; octree: Morton order);
//  - extent() is the index box the structure can hold; writes outside it throw.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/base/uninitialized_allocator.h"
#include "vdbvox/views/volume_view.h"
#include "vdbvox/base/voxel.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace vdbvox {

class NormalField;

/// One voxel of a batch.  insertBatch accepts any order (later records win);
/// each backend orders them as its build needs.
struct VoxelRecord {
    Coord coord;
    Rgba8 value;
};

/// Records as the voxelizers return them: sized without a serial zero fill,
/// so the parallel pass that writes them touches their pages first
/// (base/uninitialized_allocator.h).
using VoxelRecords = UninitializedVector<VoxelRecord>;

class Volume {
public:
    virtual ~Volume() = default;
    Volume(const Volume&) = delete;
    Volume& operator=(const Volume&) = delete;

    /// The registry name of the backend ("dense", "vdb", "octree").
    virtual const char* backendName() const = 0;

    const Transform& transform() const { return mTransform; }
    void setTransform(const Transform& xform) { mTransform = xform; }

    virtual CoordBBox extent() const = 0;
    virtual CoordBBox bounds() const = 0;
    /// The world box of the active voxels (of the extent when there are none):
    /// what a camera frames.
    WorldBox worldBounds() const;
    virtual uint64_t activeVoxelCount() const = 0;
    virtual Rgba8 getVoxel(const Coord& c) const = 0;
    virtual void setVoxel(const Coord& c, Rgba8 value) = 0;
    /// Inserts voxels (any order; a later record for the same voxel wins).  The
    /// default calls setVoxel; backends override it with a bulk build.
    virtual void insertBatch(const VoxelRecord* voxels, size_t count);
    virtual void forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const = 0;

    /// Bytes of the voxel structure itself (not of this object's bookkeeping).
    virtual size_t memoryBytes() const = 0;
    /// Backend-specific statistics (node counts, compression, ...).
    virtual Statistics statistics() const;

    /// Writes the volume in the backend's own format; atomic (temp file + rename).
    virtual void save(const std::string& path) const = 0;
    /// Throws vdbvox::Error when the volume reads its file in place and that
    /// file changed under it (another program truncated a memory-mapped
    /// .mxo): what was read since is not the file's data, so a command must
    /// not write a result from it.  Backends that copy their input never throw.
    virtual void requireSourceIntact() const {}

    /// The pointer-free view the renderers traverse.  Valid until the next mutation.
    virtual VolumeView view() const = 0;

    /// Stored per-voxel normals (volume/normal_field.h), or null: the same
    /// structure in every backend, written by each backend's format.  Edits
    /// leave it alone: an erased voxel's normal is never looked up, and a
    /// voxel set later without one is shaded with the cube face.
    const std::shared_ptr<const NormalField>& normals() const { return mNormals; }
    void setNormals(std::shared_ptr<const NormalField> normals);

protected:
    Volume() = default;

private:
    Transform mTransform;
    std::shared_ptr<const NormalField> mNormals;
};

} // namespace vdbvox
