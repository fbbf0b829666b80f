// octree_builder.cpp — bottom-up MX octree construction and cell walk (host).
#include "octree_builder.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/morton.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <limits>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <tbb/parallel_for.h>

namespace vdbvox::octree {

namespace {

/// (s + n/2) / n for n in 1..8 with constant divisors (the compiler turns
/// each into a multiply): a node closes every few voxels, so this is hot.
uint32_t roundedDivide(uint32_t s, uint32_t n)
{
    switch (n) {
    case 1: return s;
    case 2: return (s + 1) / 2;
    case 3: return (s + 1) / 3;
    case 4: return (s + 2) / 4;
    case 5: return (s + 2) / 5;
    case 6: return (s + 3) / 6;
    case 7: return (s + 3) / 7;
    default: return (s + 4) / 8;
    }
}

/// Hands memory freed to malloc back to the kernel.  The parts' arrays are
/// many mid-sized blocks from malloc's heaps; freed, they would stay in the
/// process (glibc keeps them for reuse), and the buffer filled from them
/// would come on top — the peak this assembly exists to avoid.
void returnFreedMemory()
{
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

} // namespace

uint32_t colour_math::averageColour(const uint32_t sum[4], uint32_t count)
{
    if (count == 0) return 0;
    auto ch = [&](int i) { return roundedDivide(sum[i], count); };
    uint32_t a = ch(3);
    if (a == 0) a = 1; // a present child is never empty, nor is its average
    return (ch(0) << 24) | (ch(1) << 16) | (ch(2) << 8) | a;
}

Builder::Builder(int depth, const Coord& origin) : mDepth(depth), mOrigin(origin)
{
    VDBVOX_CHECK(depth >= 1 && depth <= kOctreeMaxDepth, "octree depth ", depth, " is outside 1..", kOctreeMaxDepth);
    mOpen.resize(size_t(depth) + 1);
    mLevels.resize(size_t(depth) + 1);
    for (int a = 0; a < 3; ++a) {
        mMin[a] = std::numeric_limits<int32_t>::max();
        mMax[a] = std::numeric_limits<int32_t>::min();
    }
}

void Builder::add(uint64_t key, int level, uint32_t colour)
{
    if ((colour & 0xffu) == 0) return;
    VDBVOX_DCHECK(level >= 0 && level <= mDepth);
    VDBVOX_DCHECK(key >= mLastKeyEnd); // sorted, disjoint
    const uint64_t span = uint64_t(1) << (3 * level);
    mLastKeyEnd = key + span;
    const uint64_t previousKey = mLastKey;
    mLastKey = key;
    mVoxels += span;
    // Voxels (level 0) enter the bounds when their level-1 node closes, from
    // its child mask: one decode per node instead of one per voxel.
    if (level > 0) expandBounds(key, level);
    if (level == mDepth) { // the whole cube
        mHasRoot = true;
        mRootIsLeaf = true;
        mRootColour = colour;
        return;
    }
    // Fast path for the common case: a voxel whose level-1 parent is open.
    const OpenNode& parent = mOpen[size_t(level) + 1];
    if (parent.open && parent.prefix == key >> (3 * (level + 1)) && (level == 0 || !mOpen[size_t(level)].open)) {
        addChild(level + 1, key >> (3 * level), true, colour);
        return;
    }
    // Close, bottom-up, every open node that cannot contain this cell: those
    // at or below the cell's level, and those whose prefix differs from the
    // key's — all levels up to the highest differing bit of the previous key
    // (open nodes lie on one root path, the previous cell's).
    const uint64_t diff = key ^ previousKey;
    int highest = 0;
    for (uint64_t v = diff; v != 0; v >>= 1) ++highest;
    const int changed = std::min(mDepth, std::max(level, (highest + 2) / 3));
    for (int L = 1; L <= changed; ++L) {
        const OpenNode& n = mOpen[size_t(L)];
        if (n.open && (L <= level || n.prefix != key >> (3 * L))) close(L);
    }
    addChild(level + 1, key >> (3 * level), true, colour);
}

void Builder::expandBounds(uint64_t key, int level)
{
    uint32_t x, y, z;
    mortonDecode(key, x, y, z);
    const int32_t size = int32_t(1) << level;
    const int32_t lo[3] = {int32_t(x), int32_t(y), int32_t(z)};
    for (int a = 0; a < 3; ++a) {
        mMin[a] = std::min(mMin[a], lo[a]);
        mMax[a] = std::max(mMax[a], lo[a] + size - 1);
    }
}

void Builder::expandBoundsByVoxelMask(uint64_t nodePrefix, uint8_t mask)
{
    uint32_t x, y, z;
    mortonDecode(nodePrefix << 3, x, y, z); // the node's minimum corner
    const int32_t base[3] = {int32_t(x), int32_t(y), int32_t(z)};
    // Children with offset 0 / 1 along each axis (child index = x | y<<1 | z<<2).
    const uint8_t low[3] = {0x55, 0x33, 0x0f}, high[3] = {0xaa, 0xcc, 0xf0};
    for (int a = 0; a < 3; ++a) {
        mMin[a] = std::min(mMin[a], base[a] + ((mask & low[a]) ? 0 : 1));
        mMax[a] = std::max(mMax[a], base[a] + ((mask & high[a]) ? 1 : 0));
    }
}

void Builder::addChild(int level, uint64_t childPrefix, bool isLeaf, uint32_t colour)
{
    OpenNode& n = mOpen[size_t(level)];
    const uint64_t prefix = childPrefix >> 3;
    if (!n.open) {
        n = OpenNode();
        n.open = true;
        n.prefix = prefix;
    }
    VDBVOX_DCHECK(n.prefix == prefix);
    const int c = int(childPrefix & 7u);
    if (isLeaf) {
        n.leafMask |= uint8_t(1u << c);
        n.leafColours[c] = colour;
    } else {
        n.internalMask |= uint8_t(1u << c);
    }
    colour_math::accumulate(n.sum, colour);
    ++n.children;
}

void Builder::close(int level)
{
    OpenNode& n = mOpen[size_t(level)];
    n.open = false;
    if (level == 1 && mDepth == 1) expandBoundsByVoxelMask(n.prefix, n.leafMask);
    if (level == 2) {
        if (n.voxelMax[0] >= 0) {
            uint32_t x, y, z;
            mortonDecode(n.prefix << 6, x, y, z);
            const int32_t base[3] = {int32_t(x), int32_t(y), int32_t(z)};
            for (int a = 0; a < 3; ++a) {
                mMin[a] = std::min(mMin[a], base[a] + n.voxelMin[a]);
                mMax[a] = std::max(mMax[a], base[a] + n.voxelMax[a]);
            }
        }
    }
    bool uniform = n.leafMask == 0xffu && n.internalMask == 0;
    for (int c = 1; uniform && c < 8; ++c) uniform = n.leafColours[c] == n.leafColours[0];
    const uint64_t prefix = n.prefix;
    const uint8_t voxelMask = n.leafMask;
    // Hands this level-1 node's voxel extent to its (now open) parent.
    auto passVoxelBounds = [&] {
        if (level != 1 || mDepth == 1) return;
        OpenNode& parent = mOpen[2];
        const int c = int(prefix & 7u);
        const uint8_t low[3] = {0x55, 0x33, 0x0f}, high[3] = {0xaa, 0xcc, 0xf0};
        for (int a = 0; a < 3; ++a) {
            const int8_t offset = int8_t(((c >> a) & 1) * 2);
            const int8_t lo = int8_t(offset + ((voxelMask & low[a]) ? 0 : 1));
            const int8_t hi = int8_t(offset + ((voxelMask & high[a]) ? 1 : 0));
            parent.voxelMin[a] = std::min(parent.voxelMin[a], lo);
            parent.voxelMax[a] = std::max(parent.voxelMax[a], hi);
        }
    };
    if (uniform) {
        if (level == mDepth) {
            mHasRoot = true;
            mRootIsLeaf = true;
            mRootColour = n.leafColours[0];
        } else {
            addChild(level + 1, n.prefix, true, n.leafColours[0]);
            passVoxelBounds();
        }
        return;
    }
    LevelOut& out = mLevels[size_t(level)];
    const uint32_t aggregated = colour_math::averageColour(n.sum, n.children);
    out.internalMasks.push_back(n.internalMask);
    out.leafMasks.push_back(n.leafMask);
    out.nodeColours.push_back(aggregated);
    for (int c = 0; c < 8; ++c)
        if (n.leafMask & (1u << c)) out.leafColours.push_back(n.leafColours[c]);
    if (level == mDepth) {
        mHasRoot = true;
        mRootIsLeaf = false;
    } else {
        addChild(level + 1, n.prefix, false, aggregated);
        passVoxelBounds();
    }
}

void bulk::buildLevelsFromCells(int fromLevel, int toLevel, std::vector<LevelCell>& cells,
                                std::vector<LevelArrays>& levels)
{
    std::vector<LevelCell> above;
    for (int L = fromLevel; L <= toLevel; ++L) {
        LevelArrays& out = levels[size_t(L)];
        above.clear();
        above.reserve(cells.size() / 2 + 1);
        size_t i = 0;
        while (i < cells.size()) {
            const uint64_t parent = cells[i].prefix >> 3;
            uint8_t internal = 0, leaf = 0;
            uint32_t leafCols[8];
            uint32_t nLeaf = 0, n = 0;
            uint32_t sum[4] = {0, 0, 0, 0};
            for (; i < cells.size() && (cells[i].prefix >> 3) == parent; ++i) {
                const int c = int(cells[i].prefix & 7u);
                if (cells[i].isNode) internal |= uint8_t(1u << c);
                else {
                    leaf |= uint8_t(1u << c);
                    leafCols[nLeaf++] = cells[i].colour;
                }
                colour_math::accumulate(sum, cells[i].colour);
                ++n;
            }
            bool uniform = leaf == 0xffu;
            for (uint32_t k = 1; uniform && k < 8; ++k) uniform = leafCols[k] == leafCols[0];
            if (uniform) {
                above.push_back({parent, leafCols[0], false});
                continue;
            }
            const uint32_t agg = colour_math::averageColour(sum, n);
            out.internalMasks.push_back(internal);
            out.leafMasks.push_back(leaf);
            out.nodeColours.push_back(agg);
            out.leafColours.insert(out.leafColours.end(), leafCols, leafCols + nLeaf);
            above.push_back({parent, agg, true});
        }
        cells.swap(above);
    }
}

Buffer assembleFromSubtrees(int depth, const Coord& origin, int top, std::vector<Subtree>& parts, RootState root)
{
    VDBVOX_CHECK(top >= 1 && top <= depth, "internal: subtrees of ", top, " levels in a tree of ", depth);
    size_t topCells = 0;
    for (const Subtree& part : parts) topCells += part.cells.size();
    std::vector<bulk::LevelCell> cells;
    cells.reserve(topCells);
    for (const Subtree& part : parts) cells.insert(cells.end(), part.cells.begin(), part.cells.end());
    std::vector<LevelArrays> above(size_t(depth) + 1);
    std::vector<LevelParts> pieces(size_t(depth) + 1);
    if (cells.empty()) return assembleBuffer(depth, origin, pieces, RootState{});
    bulk::buildLevelsFromCells(top + 1, depth, cells, above);
    // `cells` now holds the root (prefix 0) as a node or a uniform cell.
    root.hasRoot = true;
    root.rootIsLeaf = !cells.front().isNode;
    root.rootColour = root.rootIsLeaf ? cells.front().colour : 0;
    if (!root.rootIsLeaf)
        for (int L = 1; L <= depth; ++L) {
            if (L > top) pieces[size_t(L)].push_back(&above[size_t(L)]);
            else
                for (Subtree& part : parts) // (a range never built has no levels)
                    if (size_t(L) < part.levels.size()) pieces[size_t(L)].push_back(&part.levels[size_t(L)]);
        }
    return assembleBuffer(depth, origin, pieces, root);
}

Buffer emptyBuffer(int depth, const Coord& origin)
{
    Builder b(depth, origin);
    return b.finish();
}

Buffer Builder::finish()
{
    if (!mRootIsLeaf)
        for (int L = 1; L <= mDepth; ++L)
            if (mOpen[size_t(L)].open) close(L);
    RootState root;
    root.hasRoot = mHasRoot;
    root.rootIsLeaf = mRootIsLeaf;
    root.rootColour = mRootColour;
    root.voxels = mVoxels;
    for (int a = 0; a < 3; ++a) {
        root.boundsMin[a] = mMin[a];
        root.boundsMax[a] = mMax[a];
    }
    return assembleBuffer(mDepth, mOrigin, mLevels, root);
}

Buffer assembleBuffer(int depth, const Coord& origin, std::vector<LevelArrays>& levels, const RootState& root)
{
    std::vector<LevelParts> parts(levels.size());
    for (size_t L = 0; L < levels.size(); ++L) parts[L].push_back(&levels[L]);
    return assembleBuffer(depth, origin, parts, root);
}

Buffer assembleBuffer(int depth, const Coord& origin, std::vector<LevelParts>& levels, const RootState& root)
{
    OctreeHeader h{};
    h.depth = uint32_t(depth);
    h.origin[0] = origin.x;
    h.origin[1] = origin.y;
    h.origin[2] = origin.z;
    h.activeVoxels = root.voxels;
    if (!root.hasRoot) {
        h.flags = kOctreeEmpty;
    } else {
        if (root.rootIsLeaf) {
            h.flags = kOctreeRootIsLeaf;
            h.rootColour = root.rootColour;
        }
        for (int a = 0; a < 3; ++a) {
            h.boundsMin[a] = root.boundsMin[a] + origin[a];
            h.boundsMax[a] = root.boundsMax[a] + origin[a];
        }
    }

    // Lay the levels out after the header: groups, node colours, leaf colours,
    // each 8-byte aligned.
    size_t offset = alignUp(sizeof(OctreeHeader), 8);
    const bool hasLevels = root.hasRoot && !root.rootIsLeaf;
    if (hasLevels) {
        for (int L = depth; L >= 1; --L) {
            size_t nodes = 0, leaves = 0;
            for (const LevelArrays* part : levels[size_t(L)]) {
                nodes += part->internalMasks.size();
                leaves += part->leafColours.size();
            }
            VDBVOX_CHECK(nodes <= std::numeric_limits<uint32_t>::max() &&
                             leaves <= std::numeric_limits<uint32_t>::max(),
                         "octree level ", L, " has more nodes than its 32-bit counts can address");
            OctreeLevel& hl = h.levels[L];
            hl.nodeCount = uint32_t(nodes);
            hl.leafCount = uint32_t(leaves);
            hl.groupsOffset = offset;
            offset += alignUp(size_t((hl.nodeCount + 7) / 8) * sizeof(OctreeGroup), 8);
            hl.coloursOffset = offset;
            offset += alignUp(size_t(hl.nodeCount) * 4, 8);
            hl.leavesOffset = offset;
            offset += alignUp(size_t(hl.leafCount) * 4, 8);
        }
    }
    h.bufferBytes = offset;
    // Sized without being written: the big allocation comes straight from
    // the kernel, and each page is first touched below by the level that
    // fills it — every byte is written once (padding explicitly zeroed), so
    // the buffer stays canonical.
    Buffer buffer(offset / 8);
    auto* bytes = reinterpret_cast<uint8_t*>(buffer.data());
    std::memset(bytes, 0, alignUp(sizeof(OctreeHeader), 8));
    std::memcpy(bytes, &h, sizeof h);
    if (!hasLevels) return buffer;

    // Level by level and part by part, each part freed as soon as it is
    // copied: the tree moves from the parts into the buffer instead of being
    // held twice (a big chunked build's peak).  A part's copy runs in
    // parallel over blocks of its nodes and of its leaves.
    size_t freedSinceTrim = 0;
    for (int L = 1; L <= depth; ++L) {
        LevelParts& lv = levels[size_t(L)];
        const OctreeLevel& hl = h.levels[L];
        const size_t levelEnd = L > 1 ? size_t(h.levels[L - 1].groupsOffset) : size_t(h.bufferBytes);
        auto* groups = reinterpret_cast<OctreeGroup*>(bytes + hl.groupsOffset);
        const size_t groupCount = (size_t(hl.nodeCount) + 7) / 8;
        if (groupCount > 0) groups[groupCount - 1] = OctreeGroup{}; // its absent nodes' mask bytes are zero
        size_t nodeAt = 0, leafAt = 0;                              // the part's first node and leaf in the level
        for (LevelArrays* part : lv) {
            constexpr size_t kBlock = size_t(1) << 16;
            const size_t nodes = part->internalMasks.size(), leaves = part->leafColours.size();
            tbb::parallel_for(size_t(0), (nodes + kBlock - 1) / kBlock, [&](size_t b) {
                const size_t i0 = b * kBlock, i1 = std::min(nodes, i0 + kBlock);
                std::memcpy(bytes + hl.coloursOffset + (nodeAt + i0) * 4, part->nodeColours.data() + i0, (i1 - i0) * 4);
                for (size_t i = i0; i < i1; ++i) {
                    // Byte j of a group's masks is node 8g+j (little-endian host).
                    const size_t node = nodeAt + i;
                    auto* g = reinterpret_cast<uint8_t*>(&groups[node / 8]);
                    g[offsetof(OctreeGroup, internalMasks) + node % 8] = part->internalMasks[i];
                    g[offsetof(OctreeGroup, leafMasks) + node % 8] = part->leafMasks[i];
                }
            });
            tbb::parallel_for(size_t(0), (leaves + kBlock - 1) / kBlock, [&](size_t b) {
                const size_t i0 = b * kBlock, i1 = std::min(leaves, i0 + kBlock);
                std::memcpy(bytes + hl.leavesOffset + (leafAt + i0) * 4, part->leafColours.data() + i0, (i1 - i0) * 4);
            });
            nodeAt += nodes;
            leafAt += leaves;
            freedSinceTrim += nodes * 6 + leaves * 4;
            *part = LevelArrays{};
            if (freedSinceTrim >= (size_t(64) << 20)) {
                returnFreedMemory();
                freedSinceTrim = 0;
            }
        }
        // The padding after the colour arrays.
        const size_t coloursEnd = hl.coloursOffset + size_t(hl.nodeCount) * 4;
        std::memset(bytes + coloursEnd, 0, hl.leavesOffset - coloursEnd);
        const size_t leavesEnd = hl.leavesOffset + size_t(hl.leafCount) * 4;
        std::memset(bytes + leavesEnd, 0, levelEnd - leavesEnd);
        // Each group's bases are the children of all earlier groups: block
        // sums in parallel, their running total, then the groups.
        constexpr size_t kGroupBlock = size_t(1) << 14;
        const size_t groupBlocks = (groupCount + kGroupBlock - 1) / kGroupBlock;
        std::vector<std::pair<uint32_t, uint32_t>> blockBase(groupBlocks + 1, {0, 0});
        tbb::parallel_for(size_t(0), groupBlocks, [&](size_t b) {
            uint32_t internal = 0, leaf = 0;
            for (size_t g = b * kGroupBlock, e = std::min(groupCount, g + kGroupBlock); g < e; ++g) {
                internal += uint32_t(popcount64(groups[g].internalMasks));
                leaf += uint32_t(popcount64(groups[g].leafMasks));
            }
            blockBase[b + 1] = {internal, leaf};
        });
        for (size_t b = 0; b < groupBlocks; ++b) {
            blockBase[b + 1].first += blockBase[b].first;
            blockBase[b + 1].second += blockBase[b].second;
        }
        tbb::parallel_for(size_t(0), groupBlocks, [&](size_t b) {
            uint32_t internal = blockBase[b].first, leaf = blockBase[b].second;
            for (size_t g = b * kGroupBlock, e = std::min(groupCount, g + kGroupBlock); g < e; ++g) {
                groups[g].internalBase = internal;
                groups[g].leafBase = leaf;
                internal += uint32_t(popcount64(groups[g].internalMasks));
                leaf += uint32_t(popcount64(groups[g].leafMasks));
            }
        });
    }
    return buffer;
}

namespace {

void walk(const OctreeView& v, int level, uint32_t node, uint64_t prefix, int minLevel,
          const std::function<void(const Cell&)>& fn)
{
    if (level <= minLevel) {
        fn(Cell{prefix << (3 * level), uint32_t(level), v.nodeColour(level, node)});
        return;
    }
    for (int c = 0; c < 8; ++c) {
        const OctreeView::ChildRef ch = v.child(level, node, c);
        const uint64_t childPrefix = (prefix << 3) | uint64_t(c);
        if (ch.kind == OctreeView::Child::Leaf)
            fn(Cell{childPrefix << (3 * (level - 1)), uint32_t(level - 1), v.leafColour(level, ch.index)});
        else if (ch.kind == OctreeView::Child::Node) walk(v, level - 1, ch.index, childPrefix, minLevel, fn);
    }
}

} // namespace

void forEachCell(const OctreeView& view, const std::function<void(const Cell&)>& fn, int minLevel)
{
    const OctreeHeader& h = view.header;
    if (h.flags & kOctreeEmpty) return;
    if (h.flags & kOctreeRootIsLeaf) {
        fn(Cell{0, h.depth, h.rootColour});
        return;
    }
    walk(view, int(h.depth), 0, 0, std::max(minLevel, 0), fn);
}

} // namespace vdbvox::octree
