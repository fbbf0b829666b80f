// octree_volume.cpp — OctreeVolume: buffered edits merged into a minimal MX
// octree in linear passes (host).
#include "vdbvox/octree/octree_volume.h"

#include "octree_builder.h"
#include "octree_format.h"

#include "vdbvox/base/content_stamp.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/morton.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/radix_sort.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/base/uninitialized_allocator.h"

#include <algorithm>
#include <atomic>
#include <array>
#include <cstring>
#include <limits>
#include <memory>
#include <type_traits>
#include <variant>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

namespace vdbvox {

using octree::Cell;

namespace {

/// A pending voxel edit (Morton key, colour; colour 0 erases) packed into one
/// word: trees up to 1024^3 have keys of at most 30 bits.  Sorting 8-byte
/// edits moves half the bytes of the wide form.
struct PackedEdit {
    uint64_t bits;
    static constexpr int kMaxKeyBits = 32;
    static PackedEdit make(uint64_t key, uint32_t colour) { return {(key << 32) | colour}; }
    uint64_t key() const { return bits >> 32; }
    uint32_t colour() const { return uint32_t(bits); }
};

/// The same for deeper trees (keys up to 60 bits).
struct WideEdit {
    uint64_t k;
    uint32_t c;
    uint32_t unused;
    static constexpr int kMaxKeyBits = 64;
    static WideEdit make(uint64_t key, uint32_t colour) { return {key, colour, 0}; }
    uint64_t key() const { return k; }
    uint32_t colour() const { return c; }
};

} // namespace

struct OctreeVolume::PendingEdits {
    // Default-initialising: growing the list for a batch must not zero-fill
    // (serially) memory the parallel encoder overwrites at once.
    template <class T>
    using EditList = UninitializedVector<T>;
    std::variant<EditList<PackedEdit>, EditList<WideEdit>> edits;
    // What the bulk build needs to skip work: whether any edit erases, and
    // the bounds (relative to the cube) of the voxels set.
    bool anyErase = false;
    int32_t setMin[3];
    int32_t setMax[3];
    explicit PendingEdits(int depth)
    {
        if (3 * depth <= PackedEdit::kMaxKeyBits) edits = EditList<PackedEdit>();
        else edits = EditList<WideEdit>();
        reset();
    }
    void reset()
    {
        anyErase = false;
        for (int a = 0; a < 3; ++a) {
            setMin[a] = std::numeric_limits<int32_t>::max();
            setMax[a] = std::numeric_limits<int32_t>::min();
        }
    }
    void note(const Coord& relative, bool erase)
    {
        if (erase) {
            anyErase = true;
            return;
        }
        for (int a = 0; a < 3; ++a) {
            setMin[a] = std::min(setMin[a], relative[a]);
            setMax[a] = std::max(setMax[a], relative[a]);
        }
    }
    void merge(const PendingEdits& other)
    {
        anyErase = anyErase || other.anyErase;
        for (int a = 0; a < 3; ++a) {
            setMin[a] = std::min(setMin[a], other.setMin[a]);
            setMax[a] = std::max(setMax[a], other.setMax[a]);
        }
    }
    bool empty() const
    {
        return std::visit([](const auto& v) { return v.empty(); }, edits);
    }
};

namespace {

/// Sorts edits by key, stably (no work when they already are).
template <class List>
void sortEdits(List& edits)
{
    using EditT = typename List::value_type;
    if (std::is_sorted(edits.begin(), edits.end(), [](const EditT& a, const EditT& b) { return a.key() < b.key(); }))
        return;
    stableRadixSort(edits, [](const EditT& e) { return e.key(); });
}

uint64_t cellSpan(int level)
{
    return uint64_t(1) << (3 * level);
}

/// Emits `cell` into `b` with the sorted, de-duplicated edits in [first, last)
/// (all inside the cell) applied, splitting the cell only where edits fall.
template <class EditIt>
void splitApply(octree::Builder& b, uint64_t key, int level, uint32_t colour, EditIt first, EditIt last)
{
    if (first == last) {
        b.add(key, level, colour);
        return;
    }
    if (level == 0) {
        b.add(key, 0, first->colour());
        return;
    }
    const uint64_t childSpan = cellSpan(level - 1);
    for (int c = 0; c < 8; ++c) {
        const uint64_t ck = key + uint64_t(c) * childSpan;
        EditIt end =
            std::lower_bound(first, last, ck + childSpan, [](const auto& e, uint64_t k) { return e.key() < k; });
        splitApply(b, ck, level - 1, colour, first, end);
        first = end;
    }
}

} // namespace

OctreeVolume::OctreeVolume(const CoordBBox& extent, const Transform& xform) : mOrigin(extent.min), mExtent(extent)
{
    VDBVOX_CHECK(!extent.empty(), "an octree needs a non-empty extent");
    const int64_t longest = std::max({extent.dim(0), extent.dim(1), extent.dim(2)});
    const int depth = octree::depthCovering(extent);
    VDBVOX_CHECK(depth <= kOctreeMaxDepth, "an octree of ", longest, " voxels per axis needs depth ", depth,
                 ", beyond the layout's limit of ", kOctreeMaxDepth, " (", (1 << kOctreeMaxDepth), " voxels per axis)");
    mDepth = depth;
    setTransform(xform);
    adopt(octree::emptyBuffer(mDepth, mOrigin));
    mPending = std::make_unique<PendingEdits>(mDepth);
}

OctreeVolume::~OctreeVolume()
{
    retireContentStamp(mTreeStamp);
}

CoordBBox OctreeVolume::extent() const
{
    return mExtent;
}

void OctreeVolume::requireInside(const Coord& c) const
{
    const CoordBBox& e = mExtent;
    VDBVOX_CHECK(e.contains(c), "voxel (", c.x, ",", c.y, ",", c.z, ") is outside the volume's extent [", e.min.x, ",",
                 e.min.y, ",", e.min.z, "]..[", e.max.x, ",", e.max.y, ",", e.max.z, "]");
}

void OctreeVolume::setVoxel(const Coord& c, Rgba8 value)
{
    requireInside(c);
    const Coord r = c - mOrigin;
    const uint64_t key = mortonEncode(uint32_t(r.x), uint32_t(r.y), uint32_t(r.z));
    std::lock_guard<std::mutex> lock(mMutex);
    mPending->note(r, value.isEmpty());
    std::visit(
        [&](auto& v) { v.push_back(std::decay_t<decltype(v)>::value_type::make(key, value.normalized().packed())); },
        mPending->edits);
    flushIfLarge();
}

void OctreeVolume::insertBatch(const VoxelRecord* voxels, size_t count)
{
    const CoordBBox e = extent();
    std::lock_guard<std::mutex> lock(mMutex);
    std::visit(
        [&](auto& pending) {
            using EditT = typename std::decay_t<decltype(pending)>::value_type;
            const size_t start = pending.size();
            // Grow geometrically: resizing to the exact size per batch would
            // copy the whole list on every call.
            if (pending.capacity() < start + count) pending.reserve(std::max(start + count, 2 * pending.capacity()));
            pending.resize(start + count);
            EditT* out = pending.data() + start;
            const Coord origin = mOrigin;
            // Encoding and the bounds check in one parallel pass; what the
            // chunks saw is merged only once the whole batch is known to be
            // inside, so a refused batch changes nothing.
            std::mutex merge;
            PendingEdits seen(0);
            size_t firstOutside = count;
            tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 14), [&](const tbb::blocked_range<size_t>& r) {
                PendingEdits local(0);
                size_t outside = count;
                for (size_t i = r.begin(); i != r.end(); ++i) {
                    if (!e.contains(voxels[i].coord)) {
                        outside = std::min(outside, i);
                        continue;
                    }
                    const Coord q = voxels[i].coord - origin;
                    const uint32_t colour = voxels[i].value.normalized().packed();
                    out[i] = EditT::make(mortonEncode(uint32_t(q.x), uint32_t(q.y), uint32_t(q.z)), colour);
                    local.note(q, colour == 0);
                }
                std::lock_guard<std::mutex> g(merge);
                firstOutside = std::min(firstOutside, outside);
                seen.merge(local);
            });
            if (firstOutside < count) {
                pending.resize(start);
                requireInside(voxels[firstOutside].coord); // throws, naming the first voxel outside
            }
            mPending->merge(seen);
        },
        mPending->edits);
    flushIfLarge();
}

void OctreeVolume::flushIfLarge() const
{
    // Caller holds mMutex.  Merging costs O(tree + edits): waiting until the
    // edits outnumber the tree's words keeps the total linear, and the floor
    // bounds the staging of a streamed build (generation by slabs, a big
    // voxelization) to 16 Mi edits, 128-256 MiB, for trees up to 16 Mi
    // words; bigger trees buffer up to their size, capped at 128 Mi edits.
    constexpr size_t kMinEditsBeforeMerge = size_t(1) << 24;
    const size_t edits = std::visit([](const auto& v) { return v.size(); }, mPending->edits);
    // Above kMaxEditsBeforeMerge a big tree merges more often than linear
    // amortisation asks: a streamed 16384^3 build would otherwise buffer
    // edits of twice the tree's size (16 B each against 8 B words).
    constexpr size_t kMaxEditsBeforeMerge = size_t(1) << 27;
    if (edits >= std::max(kMinEditsBeforeMerge, std::min(kMaxEditsBeforeMerge, words().size))) flush();
}

void OctreeVolume::flush() const
{
    // Caller holds mMutex.
    if (mPending->empty()) return;
    const Stopwatch sw;
    std::visit(
        [&](auto& pending) {
            sortEdits(pending);
            // Last edit of each voxel wins (the sort is stable).
            size_t out = 0;
            for (size_t i = 0; i < pending.size(); ++i) {
                if (out > 0 && pending[out - 1].key() == pending[i].key()) pending[out - 1] = pending[i];
                else pending[out++] = pending[i];
            }
            pending.resize(out);

            // Bulk path: into an empty tree without erasures, one tight pass
            // per level (octree_builder.h) instead of the general merge.
            if ((treeHeader().flags & kOctreeEmpty) && !mPending->anyErase) {
                adopt(octree::buildFromSortedVoxels(
                    mDepth, mOrigin, pending.size(), [&](size_t i) { return pending[i].key(); },
                    [&](size_t i) { return pending[i].colour(); }, mPending->setMin, mPending->setMax));
                pending.clear();
                pending.shrink_to_fit();
                return;
            }

            octree::Builder b(mDepth, mOrigin);
            auto next = pending.begin();
            const auto end = pending.end();
            auto emitEditsBefore = [&](uint64_t key) {
                for (; next != end && next->key() < key; ++next) b.add(next->key(), 0, next->colour());
            };
            octree::forEachCell(treeView(), [&](const Cell& cell) {
                emitEditsBefore(cell.key);
                const uint64_t cellEnd = cell.key + cellSpan(int(cell.level));
                auto last = std::lower_bound(next, end, cellEnd, [](const auto& e, uint64_t k) { return e.key() < k; });
                splitApply(b, cell.key, int(cell.level), cell.colour, next, last);
                next = last;
            });
            emitEditsBefore(~uint64_t(0));
            adopt(b.finish());
            pending.clear();
            pending.shrink_to_fit();
        },
        mPending->edits);
    mPending->reset();
    mLastBuildMs = sw.milliseconds();
}

void OctreeVolume::insert(const Coord& c, int nodeDepth, Rgba8 value)
{
    requireInside(c);
    VDBVOX_CHECK(nodeDepth >= 0 && nodeDepth <= mDepth, "insert depth ", nodeDepth, " is outside 0..", mDepth);
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    const int level = mDepth - nodeDepth;
    const Coord r = c - mOrigin;
    const uint64_t span = cellSpan(level);
    const uint64_t regionKey = mortonEncode(uint32_t(r.x), uint32_t(r.y), uint32_t(r.z)) & ~(span - 1);
    const uint32_t colour = value.normalized().packed();

    octree::Builder b(mDepth, mOrigin);
    bool emitted = false;
    auto emitRegion = [&] {
        if (!emitted) b.add(regionKey, level, colour);
        emitted = true;
    };
    // Splits a cell that strictly contains the region down to the region's level.
    std::function<void(uint64_t, int, uint32_t)> around = [&](uint64_t key, int lvl, uint32_t col) {
        if (lvl == level) {
            emitRegion();
            return;
        }
        const uint64_t childSpan = cellSpan(lvl - 1);
        for (int ci = 0; ci < 8; ++ci) {
            const uint64_t ck = key + uint64_t(ci) * childSpan;
            if (regionKey >= ck && regionKey < ck + childSpan) around(ck, lvl - 1, col);
            else b.add(ck, lvl - 1, col);
        }
    };
    octree::forEachCell(treeView(), [&](const Cell& cell) {
        const uint64_t cellEnd = cell.key + cellSpan(int(cell.level));
        if (cell.key >= regionKey && cellEnd <= regionKey + span) return; // replaced by the region
        if (int(cell.level) > level && regionKey >= cell.key && regionKey < cellEnd) {
            around(cell.key, int(cell.level), cell.colour);
            return;
        }
        if (cell.key >= regionKey + span) emitRegion();
        b.add(cell.key, int(cell.level), cell.colour);
    });
    emitRegion();
    adopt(b.finish());
    growExtentToCells();
}

void OctreeVolume::growExtentToCells()
{
    // insert() and truncate() act on whole cells of the tree, which may reach
    // past the extent into the rest of the cube: then the extent is the cube.
    const CoordBBox b = treeView().bounds();
    if (!b.empty() && !(mExtent.contains(b.min) && mExtent.contains(b.max))) {
        const int32_t edge = int32_t(1) << mDepth;
        mExtent = CoordBBox(mOrigin, Coord(mOrigin.x + edge - 1, mOrigin.y + edge - 1, mOrigin.z + edge - 1));
    }
}

void OctreeVolume::truncate(int nodeDepth)
{
    VDBVOX_CHECK(nodeDepth >= 0 && nodeDepth <= mDepth, "truncate depth ", nodeDepth, " is outside 0..", mDepth);
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    const int minLevel = mDepth - nodeDepth;
    if (minLevel == 0) return;
    octree::Builder b(mDepth, mOrigin);
    octree::forEachCell(
        treeView(), [&](const Cell& cell) { b.add(cell.key, int(cell.level), cell.colour); }, minLevel);
    adopt(b.finish());
    growExtentToCells();
}

CoordBBox OctreeVolume::bounds() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return treeView().bounds();
}

uint64_t OctreeVolume::activeVoxelCount() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return treeHeader().activeVoxels;
}

Rgba8 OctreeVolume::getVoxel(const Coord& c) const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return treeView().value(c);
}

void OctreeVolume::forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const
{
    std::vector<uint64_t> snapshot;
    {
        std::lock_guard<std::mutex> lock(mMutex);
        flush();
        snapshot.assign(words().data, words().data + words().size); // callbacks may call back into this volume
        const OctreeHeader h = treeHeader();
        std::memcpy(snapshot.data(), &h, sizeof h); // the validated header, whatever the mapping reads now
    }
    octree::forEachCell(octree::viewOf(snapshot), [&](const Cell& cell) {
        const uint64_t n = cellSpan(int(cell.level));
        for (uint64_t k = cell.key; k < cell.key + n; ++k) {
            uint32_t x, y, z;
            mortonDecode(k, x, y, z);
            fn(Coord(int32_t(x) + mOrigin.x, int32_t(y) + mOrigin.y, int32_t(z) + mOrigin.z), Rgba8(cell.colour));
        }
    });
}

size_t OctreeVolume::memoryBytes() const
{
    // What is held now, edits not yet merged included: reading the figure
    // must not force a merge (generation checks it after every slab).
    std::lock_guard<std::mutex> lock(mMutex);
    const size_t pending = std::visit([](const auto& v) { return v.capacity() * sizeof(*v.data()); }, mPending->edits);
    return words().bytes() + pending; // a mapped tree counts too: it is the structure's size
}

std::vector<uint64_t> OctreeVolume::buffer() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    const octree::OctreeWords w = words();
    return std::vector<uint64_t>(w.data, w.data + w.size);
}

octree::OctreeWords OctreeVolume::words() const
{
    return mMapping ? octree::OctreeWords(mMappedWords, mMappedWordCount) : octree::OctreeWords(mBuffer);
}

const OctreeHeader& OctreeVolume::treeHeader() const
{
    return mMapping ? mMappedHeader : octree::headerOf(mBuffer);
}

OctreeView OctreeVolume::treeView(int lodLevel) const
{
    OctreeView v = OctreeView::over(reinterpret_cast<const uint8_t*>(words().data), treeHeader(), lodLevel);
    v.contentStamp = mTreeStamp;
    return v;
}

void OctreeVolume::adopt(UninitializedVector<uint64_t> buffer) const
{
    mBuffer = std::move(buffer);
    retireContentStamp(mTreeStamp);
    mTreeStamp = newContentStamp();
    mMapping.reset(); // the first edit of a mapped tree copies it: the file is never written
    mMappedWords = nullptr;
    mMappedWordCount = 0;
}

bool OctreeVolume::isMapped() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    return mMapping && mMapping->mapped();
}

std::vector<uint32_t> OctreeVolume::nodeCounts() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    const OctreeHeader& h = treeHeader();
    std::vector<uint32_t> counts(size_t(mDepth) + 1, 0);
    if (!(h.flags & (kOctreeEmpty | kOctreeRootIsLeaf)))
        for (int L = 1; L <= mDepth; ++L) counts[size_t(L)] = h.levels[L].nodeCount;
    return counts;
}

uint64_t OctreeVolume::nodeCount() const
{
    uint64_t n = 0;
    for (uint32_t c : nodeCounts()) n += c;
    return n;
}

OctreeView OctreeVolume::octreeView(int lodLevel) const
{
    VDBVOX_CHECK(lodLevel >= 0 && lodLevel <= mDepth, "level of detail ", lodLevel, " is outside 0..", mDepth);
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return treeView(lodLevel);
}

VolumeView OctreeVolume::view() const
{
    return octreeView(0);
}

Statistics OctreeVolume::statistics() const
{
    Statistics s = Volume::statistics();
    const std::vector<uint32_t> counts = nodeCounts();
    s.add("depth", mDepth);
    s.add("cube", detail::concat(1 << mDepth, "^3"));
    uint64_t total = 0, leaves = 0;
    std::string perLevel;
    OctreeHeader h;
    {
        std::lock_guard<std::mutex> lock(mMutex);
        flush();
        h = treeHeader(); // a copy: the tree may be replaced once the lock is gone
    }
    for (int L = mDepth; L >= 1; --L) {
        total += counts[size_t(L)];
        if (!(h.flags & (kOctreeEmpty | kOctreeRootIsLeaf))) leaves += h.levels[L].leafCount;
        perLevel += (perLevel.empty() ? "" : ",") + std::to_string(counts[size_t(L)]);
    }
    s.add("nodes", total);
    s.add("leaf_cells", leaves);
    s.add("nodes_per_level_root_first", perLevel);
    if (mLastBuildMs > 0.0) s.add("build_ms", mLastBuildMs);
    return s;
}

uint64_t OctreeVolume::pagesLostToTruncation() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    return mMapping ? mMapping->pagesLostToTruncation() : 0;
}

uint64_t OctreeVolume::estimateBytes(const CoordBBox&, uint64_t expectedVoxels)
{
    // Worst case: the pending edits (16 B each, at most 128 Mi before they
    // are merged, flushIfLarge), the sort's copy of them, and while a merge
    // runs, the old tree and the new one, each one in which no two voxels
    // share a cell (under 8 B per voxel; a solid's tree is far smaller).
    const uint64_t staged = std::min<uint64_t>(expectedVoxels, uint64_t(1) << 27);
    return 32 * staged + 16 * expectedVoxels + 4096;
}

void OctreeVolume::save(const std::string& path) const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    // A mapped tree is written straight from the mapping: checked once the
    // bytes are out and before the file replaces anything.
    octree::writeFile(path, words(), transform(), mExtent, normals().get(), [&] { requireSourceIntactLocked(); });
}

void OctreeVolume::requireSourceIntact() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    requireSourceIntactLocked();
}

void OctreeVolume::requireSourceIntactLocked() const
{
    const uint64_t lost = mMapping ? mMapping->pagesLostToTruncation() : 0;
    if (lost > 0)
        throw Error(detail::concat(mMapping->path(), ": the file was truncated by another program while it was read (",
                                   lost, lost == 1 ? " page" : " pages",
                                   " read as zeros); nothing was written from it"));
}

bool OctreeVolume::isOctreeFile(const std::string& path)
{
    return octree::hasMagic(path);
}

std::unique_ptr<OctreeVolume> OctreeVolume::load(const std::string& path, MappedFile::Mode mode)
{
    Transform xform;
    CoordBBox extent;
    std::shared_ptr<const NormalField> normals;
    const octree::LoadedTree tree = octree::readFile(MappedFile::open(path, mode), xform, extent, &normals);
    auto vol = std::make_unique<OctreeVolume>(extent, xform);
    // The volume reads the file's payload in place until its first edit.
    vol->mBuffer = {};
    vol->mMapping = tree.file;
    vol->mMappedWords = tree.words.data;
    vol->mMappedWordCount = tree.words.size;
    vol->mTreeStamp = newContentStamp();
    // Views are built from this copy: a page of the file lost to truncation
    // later reads as zeros, which the traversal takes for empty nodes, but a
    // zero header would describe another tree.
    vol->mMappedHeader = octree::headerOf(tree.words);
    vol->setNormals(std::move(normals));
    return vol;
}

std::unique_ptr<OctreeVolume> OctreeVolume::fromSortedCells(const CoordBBox& extent, const Transform& xform,
                                                            const std::function<void(const CellSink&)>& produce)
{
    auto vol = std::make_unique<OctreeVolume>(extent, xform);
    octree::Builder builder(vol->mDepth, vol->mOrigin);
    produce([&](uint64_t key, int level, uint32_t colour) { builder.add(key, level, colour); });
    vol->adopt(builder.finish());
    return vol;
}

std::unique_ptr<OctreeVolume> OctreeVolume::buildByChunks(const CoordBBox& extent, const Transform& xform,
                                                          int chunkLevel, const ChunkProducer& produce,
                                                          const ChunkUniform& uniform)
{
    const Stopwatch sw;
    auto vol = std::make_unique<OctreeVolume>(extent, xform);
    const int depth = vol->mDepth;
    chunkLevel = std::clamp(chunkLevel, 1, depth);
    const Coord origin = vol->mOrigin;
    const int64_t edge = int64_t(1) << chunkLevel;
    const uint64_t perAxis = uint64_t(1) << (depth - chunkLevel);
    const uint64_t cubes = perAxis * perAxis * perAxis;
    // Morton order of the cubes is Morton order of their voxels' keys: a
    // cube's keys form one contiguous range above every earlier cube's, so
    // each cube is a subtree of `chunkLevel` levels built alone, and the
    // subtrees in cube order make the canonical buffer (assembleFromSubtrees).
    std::vector<octree::Subtree> parts(cubes);
    std::vector<CoordBBox> cubeBounds(cubes); // relative to the origin; empty where a cube has no voxel
    std::vector<uint64_t> cubeVoxels(cubes, 0);
    auto boxOf = [&](uint64_t m) {
        uint32_t cx, cy, cz;
        mortonDecode(m, cx, cy, cz);
        const Coord lo(origin.x + int32_t(cx * edge), origin.y + int32_t(cy * edge), origin.z + int32_t(cz * edge));
        const Coord hi(lo.x + int32_t(edge - 1), lo.y + int32_t(edge - 1), lo.z + int32_t(edge - 1));
        return CoordBBox(
            Coord(std::max(lo.x, extent.min.x), std::max(lo.y, extent.min.y), std::max(lo.z, extent.min.z)),
            Coord(std::min(hi.x, extent.max.x), std::min(hi.y, extent.max.y), std::min(hi.z, extent.max.z)));
    };
    uint64_t meeting = 0; // cubes that meet the extent: the ones produced
    for (uint64_t m = 0; m < cubes; ++m) meeting += boxOf(m).empty() ? 0 : 1;
    // One bar over the cubes; the producer's own bars stay quiet, since
    // several cubes run at once and would draw over each other.
    Progress progress("building the octree by cubes", meeting);
    // One cube: produced, keyed, sorted and built into its subtree; its
    // records are freed before the next cube on this thread.
    auto buildCube = [&](uint64_t m) {
        const CoordBBox box = boxOf(m);
        // A whole cube of one colour is one uniform cell at the top level,
        // which is what its voxels would build to.
        Rgba8 same;
        if (uniform && box.dim(0) == edge && box.dim(1) == edge && box.dim(2) == edge && uniform(box, same) &&
            !same.isEmpty()) {
            parts[m].levels.assign(size_t(chunkLevel) + 1, octree::LevelArrays{});
            parts[m].cells = {octree::bulk::LevelCell{m, same.normalized().packed(), false}};
            cubeBounds[m] = CoordBBox(box.min - origin, box.max - origin);
            cubeVoxels[m] = uint64_t(edge) * uint64_t(edge) * uint64_t(edge);
            progress.advance();
            return;
        }
        VoxelRecords records;
        {
            const Progress::QuietScope quiet;
            produce(box, records);
        }
        struct Keyed {
            uint64_t key;
            uint32_t colour;
            uint32_t unused;
        };
        UninitializedVector<Keyed> keyed(records.size());
        struct Scan {
            CoordBBox bounds;
            size_t outside;
        };
        const Scan scan = tbb::parallel_reduce(
            tbb::blocked_range<size_t>(0, records.size(), 1 << 14), Scan{CoordBBox(), records.size()},
            [&](const tbb::blocked_range<size_t>& r, Scan acc) {
                for (size_t i = r.begin(); i != r.end(); ++i) {
                    const Coord& c = records[i].coord;
                    if (!box.contains(c)) acc.outside = i; // any culprit
                    const Coord q = c - origin;
                    acc.bounds.expand(q);
                    keyed[i] = {mortonEncode(uint32_t(q.x), uint32_t(q.y), uint32_t(q.z)),
                                records[i].value.normalized().packed(), 0};
                }
                return acc;
            },
            [&](Scan a, const Scan& b) {
                a.bounds.expand(b.bounds);
                if (b.outside != records.size()) a.outside = b.outside;
                return a;
            });
        VDBVOX_CHECK(scan.outside == records.size(), "internal: a chunk's producer returned voxel (",
                     records[scan.outside].coord.x, ",", records[scan.outside].coord.y, ",",
                     records[scan.outside].coord.z, ") outside its box");
        VoxelRecords().swap(records);
        stableRadixSort(keyed, [](const Keyed& k) { return k.key; });
        for (size_t i = 1; i < keyed.size(); ++i)
            VDBVOX_CHECK(keyed[i].key != keyed[i - 1].key, "internal: a chunk's producer returned one voxel twice");
        octree::buildSubtree(
            chunkLevel, 0, keyed.size(), [&](size_t i) { return keyed[i].key; },
            [&](size_t i) { return keyed[i].colour; }, parts[m]);
        // Its arrays grew by doubling: give the slack back before the next
        // cube, since the subtrees stay until the buffer is assembled.
        for (octree::LevelArrays& level : parts[m].levels) {
            level.internalMasks.shrink_to_fit();
            level.leafMasks.shrink_to_fit();
            level.nodeColours.shrink_to_fit();
            level.leafColours.shrink_to_fit();
        }
        // And its top cells, reserved for the cube's voxels: a solid cube
        // ends as one uniform cell but kept ~3 B per voxel of capacity
        // (7.5 GB for a 2048^3 solid before this).
        parts[m].cells.shrink_to_fit();
        cubeBounds[m] = scan.bounds;
        cubeVoxels[m] = keyed.size();
        progress.advance();
    };
    // Cubes in flight are bounded by the pipeline's tokens (one per thread),
    // which bounds the working set: at most that many cubes' records.  The
    // producer may therefore be called from several threads at once.
    // (--threads caps parallelism through a global_control, which the
    // arena's concurrency does not show.)
    const size_t tokens =
        std::max<size_t>(1, std::min(size_t(tbb::this_task_arena::max_concurrency()),
                                     tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    uint64_t next = 0;
    tbb::parallel_pipeline(
        tokens,
        tbb::make_filter<void, uint64_t>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> uint64_t {
            while (next < cubes && boxOf(next).empty()) ++next;
            if (next == cubes) {
                fc.stop();
                return 0;
            }
            return next++;
        }) & tbb::make_filter<uint64_t, void>(tbb::filter_mode::parallel, buildCube));
    progress.finish();
    octree::RootState root;
    CoordBBox all;
    for (uint64_t m = 0; m < cubes; ++m) {
        root.voxels += cubeVoxels[m];
        all.expand(cubeBounds[m]);
    }
    for (int a = 0; a < 3; ++a) {
        root.boundsMin[a] = all.min[a];
        root.boundsMax[a] = all.max[a];
    }
    vol->adopt(octree::assembleFromSubtrees(depth, origin, chunkLevel, parts, root));
    vol->mLastBuildMs = sw.milliseconds();
    return vol;
}

void registerOctreeBackend(BackendRegistry& registry)
{
    BackendEntry e;
    e.name = OctreeVolume::kName;
    e.description = "hand-written MX octree: minimal, pointer-free, popcount-indexed";
    e.extensions = {OctreeVolume::kExtension};
    e.canRead = &OctreeVolume::isOctreeFile;
    e.create = [](const CoordBBox& extent, const Transform& xform) -> std::unique_ptr<Volume> {
        return std::make_unique<OctreeVolume>(extent, xform);
    };
    e.open = [](const std::string& path, const OpenOptions&) -> std::unique_ptr<Volume> {
        return OctreeVolume::load(path);
    };
    e.estimateBytes = &OctreeVolume::estimateBytes;
    registry.add(std::move(e));
}

} // namespace vdbvox
