// octree_builder.h — linear-time bottom-up construction of the MX octree
// buffer from cells in Morton order, and the walk back from buffer to cells.
//
// Runs on: host.  Not thread-safe (one builder per thread).
// A cell is a uniform cube: its Morton key (of its minimum corner, relative to
// the tree origin), its level (edge 2^level voxels) and its colour.  Cells
// must arrive in ascending key order and must not overlap.  Whenever a node's
// eight children are leaf cells of one colour, the node closes as a leaf cell
// of its parent: the result is the minimal MX octree of the input.
#pragma once

#include "vdbvox/views/octree_view.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace vdbvox::octree {

struct Cell {
    uint64_t key;
    uint32_t level;
    uint32_t colour;
};

/// One level's arrays before they are laid into the buffer.
struct LevelArrays {
    std::vector<uint8_t> internalMasks;
    std::vector<uint8_t> leafMasks;
    std::vector<uint32_t> nodeColours;
    std::vector<uint32_t> leafColours;
};

/// What the root is once all levels are built.
struct RootState {
    bool hasRoot = false;
    bool rootIsLeaf = false;
    uint32_t rootColour = 0;
    uint64_t voxels = 0;
    int32_t boundsMin[3] = {0, 0, 0}; ///< relative to the cube origin
    int32_t boundsMax[3] = {0, 0, 0};
};

/// Lays levels (index = level, 1..depth) out as the final buffer.
std::vector<uint64_t> assembleBuffer(int depth, const Coord& origin, const std::vector<LevelArrays>& levels,
                                     const RootState& root);

/// The bulk path: a tree built straight from voxels that are sorted by
/// Morton key, unique and non-empty, one tight pass per level (each pass
/// groups the previous level's cells by parent).  `keys` and `colours` are
/// read through the accessors; `bounds` are the voxels' (relative) bounds.
template <class KeyAt, class ColourAt>
std::vector<uint64_t> buildFromSortedVoxels(int depth, const Coord& origin, size_t count, KeyAt keyAt,
                                            ColourAt colourAt, const int32_t boundsMin[3], const int32_t boundsMax[3]);

class Builder {
public:
    Builder(int depth, const Coord& origin);

    /// Adds a uniform cell; colour 0 (empty) is ignored.
    void add(uint64_t key, int level, uint32_t colour);
    /// Closes every open node and returns the finished buffer (8-byte words).
    std::vector<uint64_t> finish();

private:
    struct OpenNode {
        bool open = false;
        uint64_t prefix = 0; ///< key >> (3 * level) of the node
        uint8_t internalMask = 0;
        uint8_t leafMask = 0;
        uint32_t leafColours[8] = {};
        uint32_t sum[4] = {}; ///< channel sums of present children (aggregated colour)
        uint32_t children = 0;
        // Level-2 nodes: voxel bounds of their level-1 children, relative to
        // the node's corner (0..3), so one Morton decode per level-2 node
        // replaces one per level-1 node.
        int8_t voxelMin[3] = {4, 4, 4};
        int8_t voxelMax[3] = {-1, -1, -1};
    };
    using LevelOut = LevelArrays;

    void addChild(int level, uint64_t childPrefix, bool isLeaf, uint32_t colour);
    void expandBounds(uint64_t key, int level);
    void expandBoundsByVoxelMask(uint64_t nodePrefix, uint8_t mask);
    void close(int level);

    int mDepth;
    Coord mOrigin;
    std::vector<OpenNode> mOpen;   ///< index = level
    std::vector<LevelOut> mLevels; ///< index = level
    bool mRootIsLeaf = false;
    bool mHasRoot = false;
    uint32_t mRootColour = 0;
    uint64_t mLastKeyEnd = 0;
    uint64_t mLastKey = 0; ///< key of the previous cell (open nodes are its ancestors)
    uint64_t mVoxels = 0;
    int32_t mMin[3];
    int32_t mMax[3];
};

/// Calls fn for every leaf cell of the tree in ascending Morton order.  With
/// minLevel > 0, an internal node at that level is reported as one cell of its
/// aggregated colour instead of being descended (level of detail).
void forEachCell(const OctreeView& view, const std::function<void(const Cell&)>& fn, int minLevel = 0);

/// The header at the start of a buffer.
inline const OctreeHeader& headerOf(const std::vector<uint64_t>& buffer)
{
    return *reinterpret_cast<const OctreeHeader*>(buffer.data());
}

/// A view over a buffer held in host memory.
inline OctreeView viewOf(const std::vector<uint64_t>& buffer, int lodLevel = 0)
{
    OctreeView v;
    v.base = reinterpret_cast<const uint8_t*>(buffer.data());
    v.header = headerOf(buffer);
    v.lodLevel = lodLevel;
    return v;
}

/// An empty tree's buffer.
std::vector<uint64_t> emptyBuffer(int depth, const Coord& origin);

namespace colour_math {
/// Mean of present children's colours (alpha at least 1), rounded.
uint32_t averageColour(const uint32_t sum[4], uint32_t count);
inline void accumulate(uint32_t sum[4], uint32_t colour)
{
    sum[0] += colour >> 24;
    sum[1] += (colour >> 16) & 0xffu;
    sum[2] += (colour >> 8) & 0xffu;
    sum[3] += colour & 0xffu;
}
} // namespace colour_math

template <class KeyAt, class ColourAt>
std::vector<uint64_t> buildFromSortedVoxels(int depth, const Coord& origin, size_t count, KeyAt keyAt,
                                            ColourAt colourAt, const int32_t boundsMin[3], const int32_t boundsMax[3])
{
    std::vector<LevelArrays> levels(size_t(depth) + 1);
    RootState root;
    root.voxels = count;
    if (count == 0) return assembleBuffer(depth, origin, levels, root);
    for (int a = 0; a < 3; ++a) {
        root.boundsMin[a] = boundsMin[a];
        root.boundsMax[a] = boundsMax[a];
    }
    // Cells of the level below, in Morton order: prefix at that level, kind, colour.
    struct Child {
        uint64_t prefix;
        uint32_t colour;
        bool isNode;
    };
    std::vector<Child> below, above;
    below.reserve(count / 3 + 8);
    // Level 1 from the voxels directly (the hot loop: no Child records for voxels).
    {
        LevelArrays& out = levels[1];
        size_t i = 0;
        while (i < count) {
            const uint64_t parent = keyAt(i) >> 3;
            uint8_t mask = 0;
            uint32_t colours[8];
            uint32_t sum[4] = {0, 0, 0, 0};
            uint32_t n = 0;
            for (; i < count && (keyAt(i) >> 3) == parent; ++i) {
                const int c = int(keyAt(i) & 7u);
                const uint32_t col = colourAt(i);
                mask |= uint8_t(1u << c);
                colours[n++] = col;
                colour_math::accumulate(sum, col);
            }
            bool uniform = mask == 0xffu;
            for (uint32_t k = 1; uniform && k < 8; ++k) uniform = colours[k] == colours[0];
            if (uniform) {
                below.push_back({parent, colours[0], false});
                continue;
            }
            const uint32_t agg = colour_math::averageColour(sum, n);
            out.internalMasks.push_back(0);
            out.leafMasks.push_back(mask);
            out.nodeColours.push_back(agg);
            out.leafColours.insert(out.leafColours.end(), colours, colours + n); // ascending child order
            below.push_back({parent, agg, true});
        }
    }
    for (int L = 2; L <= depth; ++L) {
        LevelArrays& out = levels[size_t(L)];
        above.clear();
        size_t i = 0;
        while (i < below.size()) {
            const uint64_t parent = below[i].prefix >> 3;
            uint8_t internal = 0, leaf = 0;
            uint32_t leafCols[8];
            uint32_t nLeaf = 0, n = 0;
            uint32_t sum[4] = {0, 0, 0, 0};
            for (; i < below.size() && (below[i].prefix >> 3) == parent; ++i) {
                const int c = int(below[i].prefix & 7u);
                if (below[i].isNode) internal |= uint8_t(1u << c);
                else {
                    leaf |= uint8_t(1u << c);
                    leafCols[nLeaf++] = below[i].colour;
                }
                colour_math::accumulate(sum, below[i].colour);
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
        below.swap(above);
    }
    // `below` now holds the root (prefix 0) as a node or a uniform cell.
    root.hasRoot = true;
    root.rootIsLeaf = !below.front().isNode;
    root.rootColour = root.rootIsLeaf ? below.front().colour : 0;
    if (root.rootIsLeaf)
        for (auto& l : levels) l = LevelArrays();
    return assembleBuffer(depth, origin, levels, root);
}

} // namespace vdbvox::octree
