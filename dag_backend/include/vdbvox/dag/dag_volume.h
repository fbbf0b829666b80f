// dag_volume.h — the sparse voxel DAG backend: the MX octree's cells with
// identical subtrees stored once and the colours compressed apart.
//
// Runs on: host.  The structure is the pointer-free buffer described in
// views/dag_layout.h; DagVolume owns it.  It holds what the octree holds —
// the same uniform cells, so the same images — in far fewer bytes at high
// resolution, and is built from an octree (dag_build.h): a volume filled
// voxel by voxel goes through one.
//
// Edits are buffered, as the octree's, and applied per flush by rebuilding:
// the DAG's cells go back into an octree (one linear pass), the edits are
// merged there, and the DAG is rebuilt from it.  A node shared by many
// places cannot be changed in place, and reference-counted path copying
// would need per-node counts and a free list in a buffer that is otherwise
// immutable and canonical; a rebuild per batch keeps the buffer minimal and
// byte-identical to a fresh build, and costs O(cells + edits log edits)
// (bench_edits measures it).
// Thread safety: as Volume; const methods may flush pending edits, guarded
// by an internal mutex.
#pragma once

#include "vdbvox/base/uninitialized_allocator.h"
#include "vdbvox/views/dag_view.h"
#include "vdbvox/volume/volume.h"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vdbvox {

class OctreeVolume;
class BackendRegistry;

class DagVolume final : public Volume {
public:
    static constexpr const char* kName = "dag";
    static constexpr const char* kExtension = ".svdag";

    /// An empty DAG whose cube starts at extent.min with the smallest
    /// power-of-two edge covering the extent (at least 4: the root is a
    /// level-2 node or above).
    DagVolume(const CoordBBox& extent, const Transform& xform);
    ~DagVolume() override;

    /// The DAG of an octree's voxels (same extent, transform and normals).
    static std::unique_ptr<DagVolume> fromOctree(const OctreeVolume& tree);
    /// The octree of this DAG's cells (same extent, transform and normals).
    std::unique_ptr<OctreeVolume> toOctree() const;

    const char* backendName() const override { return kName; }
    CoordBBox extent() const override { return mExtent; }
    CoordBBox bounds() const override;
    uint64_t activeVoxelCount() const override;
    Rgba8 getVoxel(const Coord& c) const override;
    void setVoxel(const Coord& c, Rgba8 value) override;
    void insertBatch(const VoxelRecord* voxels, size_t count) override;
    void forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const override;
    size_t memoryBytes() const override;
    Statistics statistics() const override;
    void save(const std::string& path) const override;
    VolumeView view() const override;

    int depth() const { return mDepth; }
    /// View rendering cells no finer than 2^lodLevel voxels (0 = full detail).
    DagView dagView(int lodLevel = 0) const;
    /// A copy of the raw buffer (the .svdag payload and the device image).
    std::vector<uint64_t> buffer() const;
    /// Bytes of the geometry (header and node pools) and of the colours.
    uint64_t geometryBytes() const;
    uint64_t colourBytes() const;

    static std::unique_ptr<DagVolume> load(const std::string& path);
    static bool isDagFile(const std::string& path);
    static uint64_t estimateBytes(const CoordBBox& extent, uint64_t expectedVoxels);

private:
    void flush() const;
    void requireInside(const Coord& c) const;
    /// The octree a flush rebuilds through: this DAG's cells in a tree of
    /// the DAG's own cube depth.
    std::unique_ptr<OctreeVolume> cellsAsOctree() const;
    /// Makes `buffer` the DAG, under a new content stamp (its views carry it).
    void adopt(UninitializedVector<uint64_t> buffer) const;

    int mDepth = 0;
    Coord mOrigin;
    CoordBBox mExtent;
    mutable UninitializedVector<uint64_t> mBuffer;
    mutable uint64_t mStamp = 0;               ///< base/content_stamp.h; new with every buffer
    mutable std::vector<VoxelRecord> mPending; ///< edits not yet merged (later wins)
    mutable std::mutex mMutex;
    mutable double mLastBuildMs = 0.0;
};

/// Adds the "dag" backend (.svdag) to `registry`.
void registerDagBackend(BackendRegistry& registry);

} // namespace vdbvox
