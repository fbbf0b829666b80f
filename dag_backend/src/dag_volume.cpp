// dag_volume.cpp — DagVolume: buffered edits, rebuild through the octree,
// statistics, files and the registry entry (host).
#include "vdbvox/dag/dag_volume.h"

#include "dag_build.h"
#include "dag_format.h"

#include "vdbvox/base/content_stamp.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/morton.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/volume/registry.h"

#include <algorithm>
#include <cstring>

namespace vdbvox {

namespace {

int depthCovering(const CoordBBox& extent)
{
    const int64_t longest = std::max({extent.dim(0), extent.dim(1), extent.dim(2)});
    int depth = kDagMinDepth;
    while ((int64_t(1) << depth) < longest) ++depth;
    return depth;
}

/// Every voxel of the DAG's cells, in Morton order (a uniform cell of 2^L
/// voxels per axis gives its 8^L voxels).
template <class Fn>
void forEachVoxel(const DagView& view, const Coord& origin, Fn&& fn)
{
    dag::forEachCell(view, [&](uint64_t key, int level, uint32_t colour) {
        const Rgba8 value(colour);
        const uint64_t end = key + (uint64_t(1) << (3 * level));
        for (uint64_t k = key; k < end; ++k) {
            uint32_t x, y, z;
            mortonDecode(k, x, y, z);
            fn(origin + Coord(int32_t(x), int32_t(y), int32_t(z)), value);
        }
    });
}

/// Pending edits beyond which setVoxel merges them (bounds their memory).
constexpr size_t kMinFlushEdits = size_t(1) << 24;

} // namespace

DagVolume::DagVolume(const CoordBBox& extent, const Transform& xform)
    : mDepth(depthCovering(extent)), mOrigin(extent.min), mExtent(extent)
{
    VDBVOX_CHECK(!extent.empty(), "a DAG needs a non-empty extent");
    if (mDepth > kDagMaxDepth)
        throw Error(detail::concat("extent ", extent.dim(0), "x", extent.dim(1), "x", extent.dim(2),
                                   " needs a DAG deeper than ", kDagMaxDepth, " levels"));
    setTransform(xform);
    adopt(dag::emptyBuffer(mDepth, mOrigin));
}

DagVolume::~DagVolume()
{
    retireContentStamp(mStamp);
}

void DagVolume::requireInside(const Coord& c) const
{
    const CoordBBox& e = mExtent;
    VDBVOX_CHECK(e.contains(c), "voxel (", c.x, ",", c.y, ",", c.z, ") is outside the volume's extent [", e.min.x, ",",
                 e.min.y, ",", e.min.z, "]..[", e.max.x, ",", e.max.y, ",", e.max.z, "]");
}

std::unique_ptr<DagVolume> DagVolume::fromOctree(const OctreeVolume& tree)
{
    auto vol = std::make_unique<DagVolume>(tree.extent(), tree.transform());
    const Stopwatch sw;
    if (tree.depth() == vol->mDepth) {
        vol->adopt(dag::buildFromOctree(tree.octreeView()));
    } else {
        // An extent of at most 2 voxels per axis: the octree is shallower
        // than the DAG's smallest cube, so its voxels go in one by one.
        tree.forEachActive([&](const Coord& c, Rgba8 v) { vol->mPending.push_back({c, v}); });
        vol->flush();
    }
    vol->mLastBuildMs = sw.milliseconds();
    vol->setNormals(tree.normals());
    return vol;
}

std::unique_ptr<OctreeVolume> DagVolume::cellsAsOctree() const
{
    const int32_t edge = int32_t(1) << mDepth;
    // The octree of the extent has the DAG's depth except for the tiniest
    // extents, which the DAG rounds up to 4^3: then the tree takes the cube.
    CoordBBox box = mExtent;
    if (std::max({mExtent.dim(0), mExtent.dim(1), mExtent.dim(2)}) <= edge / 2)
        box = CoordBBox(mOrigin, mOrigin + Coord(edge - 1, edge - 1, edge - 1));
    const DagView view = dag::viewOf(mBuffer);
    return OctreeVolume::fromSortedCells(box, transform(),
                                         [&](const OctreeVolume::CellSink& sink) { dag::forEachCell(view, sink); });
}

std::unique_ptr<OctreeVolume> DagVolume::toOctree() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    std::unique_ptr<OctreeVolume> tree;
    if (std::max({mExtent.dim(0), mExtent.dim(1), mExtent.dim(2)}) > (int64_t(1) << mDepth) / 2) {
        tree = cellsAsOctree();
    } else {
        tree = std::make_unique<OctreeVolume>(mExtent, transform());
        std::vector<VoxelRecord> voxels;
        forEachVoxel(dag::viewOf(mBuffer), mOrigin, [&](const Coord& c, Rgba8 v) { voxels.push_back({c, v}); });
        tree->insertBatch(voxels.data(), voxels.size());
    }
    tree->setNormals(normals());
    return tree;
}

void DagVolume::flush() const
{
    if (mPending.empty()) return;
    const Stopwatch sw;
    std::unique_ptr<OctreeVolume> tree = cellsAsOctree();
    tree->insertBatch(mPending.data(), mPending.size());
    mPending.clear();
    mPending.shrink_to_fit();
    adopt(dag::buildFromOctree(tree->octreeView()));
    mLastBuildMs = sw.milliseconds();
}

CoordBBox DagVolume::bounds() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return dag::viewOf(mBuffer).bounds();
}

uint64_t DagVolume::activeVoxelCount() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return dag::headerOf(mBuffer).activeVoxels;
}

Rgba8 DagVolume::getVoxel(const Coord& c) const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return dag::viewOf(mBuffer).value(c);
}

void DagVolume::setVoxel(const Coord& c, Rgba8 value)
{
    requireInside(c);
    std::lock_guard<std::mutex> lock(mMutex);
    mPending.push_back({c, value.normalized()});
    if (mPending.size() >= std::max<uint64_t>(kMinFlushEdits, dag::headerOf(mBuffer).cellCount)) flush();
}

void DagVolume::insertBatch(const VoxelRecord* voxels, size_t count)
{
    for (size_t i = 0; i < count; ++i) requireInside(voxels[i].coord);
    std::lock_guard<std::mutex> lock(mMutex);
    mPending.insert(mPending.end(), voxels, voxels + count);
}

void DagVolume::forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    forEachVoxel(dag::viewOf(mBuffer), mOrigin, fn);
}

size_t DagVolume::memoryBytes() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return mBuffer.size() * sizeof(uint64_t);
}

uint64_t DagVolume::colourBytes() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    const DagHeader& h = dag::headerOf(mBuffer);
    return h.bufferBytes - h.colours.paletteOffset;
}

uint64_t DagVolume::geometryBytes() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return dag::headerOf(mBuffer).colours.paletteOffset;
}

Statistics DagVolume::statistics() const
{
    Statistics s = Volume::statistics();
    DagHeader h;
    double buildMs = 0.0;
    {
        std::lock_guard<std::mutex> lock(mMutex);
        flush();
        h = dag::headerOf(mBuffer);
        buildMs = mLastBuildMs;
    }
    s.add("depth", mDepth);
    s.add("cube", detail::concat(int64_t(1) << mDepth, "^3"));
    s.add("cells", h.cellCount);
    std::string shared, unshared;
    uint64_t nodes = 0, instances = 0;
    for (int L = mDepth; L >= 1; --L) {
        shared += (shared.empty() ? "" : ",") + std::to_string(h.levels[L].nodeCount);
        unshared += (unshared.empty() ? "" : ",") + std::to_string(h.levels[L].instances);
        if (L >= kDagMinDepth) {
            nodes += h.levels[L].nodeCount;
            instances += h.levels[L].instances;
        }
    }
    s.add("nodes", nodes);
    s.add("nodes_before_sharing", instances);
    s.add("nodes_per_level_root_first", shared);
    s.add("nodes_per_level_before_sharing", unshared);
    const uint64_t geometry = h.colours.paletteOffset, colours = h.bufferBytes - h.colours.paletteOffset;
    const double voxels = double(std::max<uint64_t>(1, h.activeVoxels));
    s.add("geometry_bytes", geometry);
    s.add("colour_bytes", colours);
    s.add("geometry_bits_per_voxel", 8.0 * double(geometry) / voxels);
    s.add("colour_bits_per_voxel", 8.0 * double(colours) / voxels);
    s.add("bytes_per_voxel", double(h.bufferBytes) / voxels);
    s.add("palette_colours", uint64_t(h.colours.paletteCount));
    if (buildMs > 0.0) s.add("build_ms", buildMs);
    return s;
}

void DagVolume::save(const std::string& path) const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    dag::writeFile(path, mBuffer, transform(), mExtent, normals().get());
}

void DagVolume::adopt(UninitializedVector<uint64_t> buffer) const
{
    mBuffer = std::move(buffer);
    retireContentStamp(mStamp);
    mStamp = newContentStamp();
}

DagView DagVolume::dagView(int lodLevel) const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    DagView v = dag::viewOf(mBuffer, lodLevel);
    v.contentStamp = mStamp;
    return v;
}

VolumeView DagVolume::view() const
{
    return dagView(0);
}

std::vector<uint64_t> DagVolume::buffer() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    flush();
    return std::vector<uint64_t>(mBuffer.begin(), mBuffer.end());
}

std::unique_ptr<DagVolume> DagVolume::load(const std::string& path)
{
    Transform xform;
    CoordBBox extent;
    std::shared_ptr<const NormalField> normals;
    dag::Buffer buffer = dag::readFile(path, xform, extent, &normals);
    auto vol = std::make_unique<DagVolume>(extent, xform);
    if (int(dag::headerOf(buffer).depth) != vol->mDepth)
        throw Error(detail::concat(path, ": the DAG's depth ", dag::headerOf(buffer).depth, " is not the ", vol->mDepth,
                                   " its extent needs"));
    vol->adopt(std::move(buffer));
    vol->setNormals(std::move(normals));
    return vol;
}

bool DagVolume::isDagFile(const std::string& path)
{
    return dag::hasMagic(path);
}

uint64_t DagVolume::estimateBytes(const CoordBBox& extent, uint64_t expectedVoxels)
{
    // A build holds the pending voxels (16 B each), the octree they go
    // through (its own estimate) and the builder's per-node arrays (cells,
    // ids, offsets, hashes: ~40 B per octree node, at most one node per two
    // surface voxels), then the DAG itself (smaller than the octree).
    return 16 * expectedVoxels + OctreeVolume::estimateBytes(extent, expectedVoxels) + 20 * expectedVoxels + 4096;
}

void registerDagBackend(BackendRegistry& registry)
{
    BackendEntry e;
    e.name = DagVolume::kName;
    e.description = "sparse voxel DAG: the MX octree with identical subtrees shared, colours compressed apart";
    e.extensions = {DagVolume::kExtension};
    e.canRead = &DagVolume::isDagFile;
    e.create = [](const CoordBBox& extent, const Transform& xform) -> std::unique_ptr<Volume> {
        return std::make_unique<DagVolume>(extent, xform);
    };
    e.open = [](const std::string& path, const OpenOptions&) -> std::unique_ptr<Volume> {
        return DagVolume::load(path);
    };
    e.estimateBytes = &DagVolume::estimateBytes;
    // An octree's cells are the DAG's: built from them in one pass.
    e.convertFrom = [](const Volume& source) -> std::unique_ptr<Volume> {
        if (const auto* tree = dynamic_cast<const OctreeVolume*>(&source)) return DagVolume::fromOctree(*tree);
        return nullptr;
    };
    registry.add(std::move(e));
}

} // namespace vdbvox
