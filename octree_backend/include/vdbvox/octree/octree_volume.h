// octree_volume.h — the MX octree backend (the thesis's Octree class, rebuilt).
//
// Runs on: host.  The structure is the pointer-free buffer described in
// views/octree_view.h; OctreeVolume owns it and keeps it minimal (identical
// children merged) after every change.
//
// Edits are buffered: setVoxel/erase append to a pending list that is merged
// into the tree in one linear pass (decode to Morton-ordered cells, apply the
// sorted edits, rebuild bottom-up) when the list outgrows the tree (and 16 Mi
// edits) or when anything reads the volume.  A batch of N edits thus costs
// O(tree + N log N) instead of N rebuilds.
// Thread safety: as Volume; const methods may flush pending edits, guarded by
// an internal mutex.
//
// Loading: load() maps the .mxo file (base/mapped_file.h) and, once the
// header, checksum and structure are validated, reads the tree in place; the
// first edit copies it into memory the volume owns, so a file is never
// written through its mapping.
#pragma once

#include "vdbvox/base/mapped_file.h"
#include "vdbvox/base/uninitialized_allocator.h"
#include "vdbvox/views/octree_view.h"
#include "vdbvox/volume/volume.h"

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vdbvox {

namespace octree {
struct OctreeWords;
}

class OctreeVolume final : public Volume {
public:
    static constexpr const char* kName = "octree";
    static constexpr const char* kExtension = ".mxo";

    /// An empty tree whose cube starts at extent.min and has the smallest
    /// power-of-two edge covering the extent.  Throws beyond kOctreeMaxDepth.
    /// The cube is the structure's business: extent() is `extent`, and only
    /// voxels inside it can be set, so no output format sees the rounding.
    OctreeVolume(const CoordBBox& extent, const Transform& xform);
    ~OctreeVolume() override;

    const char* backendName() const override { return kName; }
    CoordBBox extent() const override;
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

    /// Tree depth: the cube has 2^depth voxels per axis.
    int depth() const { return mDepth; }
    /// Sets the uniform cell of size 2^(depth - nodeDepth) containing `c` to
    /// `value` (alpha 0 erases it), subdividing or merging as needed.  nodeDepth
    /// counts from the root (0) to the voxels (depth()).  A cell reaching past
    /// the extent makes the extent the whole cube (so does truncate()).
    void insert(const Coord& c, int nodeDepth, Rgba8 value);
    void erase(const Coord& c) { setVoxel(c, Rgba8()); }
    /// Drops the levels below `nodeDepth` (lossy level of detail): each node at
    /// that depth becomes a uniform cell of its aggregated colour.
    void truncate(int nodeDepth);
    /// Nodes per level (index = level, 1..depth), for statistics and tests.
    std::vector<uint32_t> nodeCounts() const;
    uint64_t nodeCount() const;
    /// View rendering cells no finer than 2^lodLevel voxels (0 = full detail).
    OctreeView octreeView(int lodLevel = 0) const;
    /// A copy of the raw buffer (the .mxo payload and the device image).
    std::vector<uint64_t> buffer() const;
    /// True while the tree is read in place from a memory-mapped file.
    bool isMapped() const;
    /// Pages of the mapped file that read as zeros because another program
    /// truncated the file after it was validated (0 when not mapped): a
    /// caller that sees a non-zero count must not trust what it read.
    uint64_t pagesLostToTruncation() const;
    void requireSourceIntact() const override;

    /// What buildByChunks asks for: every voxel inside `box`, written to
    /// `out` (unique coordinates, any order).  Called from several threads
    /// at once, for different boxes.
    using ChunkProducer = std::function<void(const CoordBBox& box, VoxelRecords& out)>;
    /// Builds the tree of `extent` chunk by chunk: the cubes of 2^chunkLevel
    /// voxels that meet the extent, each produced, sorted and built into its
    /// own subtree — one cube per thread at a time — and the subtrees laid
    /// out in Morton order.  Only the subtrees and one cube per thread are
    /// ever held: no edit list, no merge.  The result is the tree insertBatch
    /// of all the voxels would build (the layout is canonical).
    /// Optional shortcut for buildByChunks: true (and the colour) when every
    /// voxel of the whole cube `box` has that one colour — the inside of a
    /// solid — so the cube becomes one uniform cell without its voxels.
    using ChunkUniform = std::function<bool(const CoordBBox& box, Rgba8& colour)>;
    static std::unique_ptr<OctreeVolume> buildByChunks(const CoordBBox& extent, const Transform& xform, int chunkLevel,
                                                       const ChunkProducer& produce,
                                                       const ChunkUniform& uniform = ChunkUniform());

    /// Receives uniform cells for fromSortedCells: the Morton key of the
    /// cell's corner relative to the cube's corner, its level (edge 2^level)
    /// and its packed colour.
    using CellSink = std::function<void(uint64_t key, int level, uint32_t colour)>;
    /// The tree of `extent` made from uniform cells that `produce` hands to
    /// its sink in ascending key order, without overlaps (another structure
    /// holding the same cells, e.g. the DAG backend): one linear pass, no
    /// edit list.  Cells of one colour that fill a node merge as usual.
    static std::unique_ptr<OctreeVolume> fromSortedCells(const CoordBBox& extent, const Transform& xform,
                                                         const std::function<void(const CellSink&)>& produce);

    /// Opens a .mxo file: mapped (the default; VDBVOX_MMAP=0 turns mapping
    /// off) or read into memory.  Both validate every byte before use.
    static std::unique_ptr<OctreeVolume> load(const std::string& path, MappedFile::Mode mode = MappedFile::Mode::Map);
    static bool isOctreeFile(const std::string& path);
    static uint64_t estimateBytes(const CoordBBox& extent, uint64_t expectedVoxels);

private:
    struct PendingEdits;
    void flush() const;
    void flushIfLarge() const;
    void requireInside(const Coord& c) const;
    void growExtentToCells();
    /// The tree's words: the mapping's payload until the first edit, then mBuffer.
    octree::OctreeWords words() const;
    /// requireSourceIntact with mMutex held.
    void requireSourceIntactLocked() const;
    /// The validated header and a view of the tree as it is now.
    const OctreeHeader& treeHeader() const;
    OctreeView treeView(int lodLevel = 0) const;
    /// Makes `buffer` the tree and lets go of any mapping.
    void adopt(UninitializedVector<uint64_t> buffer) const;

    int mDepth = 0;
    Coord mOrigin;
    CoordBBox mExtent; ///< what was asked for; the cube [mOrigin, mOrigin + 2^mDepth) covers it
    // The buffer is held as 64-bit words so every OctreeGroup is aligned.
    mutable UninitializedVector<uint64_t> mBuffer;      ///< octree::Buffer
    mutable std::shared_ptr<const MappedFile> mMapping; ///< the loaded file, while the tree is read from it
    mutable const uint64_t* mMappedWords = nullptr;     ///< its payload
    mutable size_t mMappedWordCount = 0;
    OctreeHeader mMappedHeader{};           ///< the mapping's header as validated
    std::unique_ptr<PendingEdits> mPending; ///< edits not yet merged into mBuffer
    mutable std::mutex mMutex;
    mutable double mLastBuildMs = 0.0; ///< duration of the last merge of pending edits
    /// New whenever the tree is replaced (adopt(), load()); views carry it.
    mutable uint64_t mTreeStamp = 0;
};

class BackendRegistry;
/// Adds the "octree" backend (.mxo) to `registry`.
void registerOctreeBackend(BackendRegistry& registry);

} // namespace vdbvox
