// octree_builder.h — linear-time bottom-up construction of the MX octree
// buffer from cells in Morton order, and the walk back from buffer to cells.
//
// Runs on: host.  Builder is not thread-safe (one per thread); the bulk path
// buildFromSortedVoxels uses TBB internally.
// A cell is a uniform cube: its Morton key (of its minimum corner, relative to
// the tree origin), its level (edge 2^level voxels) and its colour.  Cells
// must arrive in ascending key order and must not overlap.  Whenever a node's
// eight children are leaf cells of one colour, the node closes as a leaf cell
// of its parent: the result is the minimal MX octree of the input.
#pragma once

#include "vdbvox/base/uninitialized_allocator.h"
#include "vdbvox/views/octree_view.h"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include <tbb/parallel_for.h>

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

/// A tree's buffer: 8-byte words, sized without being zero-filled (the
/// assembly writes every byte once, padding included).
using Buffer = UninitializedVector<uint64_t>;

/// Lays levels (index = level, 1..depth) out as the final buffer.  The
/// levels are consumed: each one's arrays are freed once copied, so the tree
/// is never held twice.
Buffer assembleBuffer(int depth, const Coord& origin, std::vector<LevelArrays>& levels, const RootState& root);
/// One level's arrays in key order, held in pieces (built in parallel).
using LevelParts = std::vector<LevelArrays*>;
/// The same from pieces, without first concatenating them (consumed too).
Buffer assembleBuffer(int depth, const Coord& origin, std::vector<LevelParts>& levels, const RootState& root);

/// The bulk path: a tree built straight from voxels that are sorted by
/// Morton key, unique and non-empty, one tight pass per level (each pass
/// groups the previous level's cells by parent).  `keys` and `colours` are
/// read through the accessors; `bounds` are the voxels' (relative) bounds.
template <class KeyAt, class ColourAt>
Buffer buildFromSortedVoxels(int depth, const Coord& origin, size_t count, KeyAt keyAt, ColourAt colourAt,
                             const int32_t boundsMin[3], const int32_t boundsMax[3]);

class Builder {
public:
    Builder(int depth, const Coord& origin);

    /// Adds a uniform cell; colour 0 (empty) is ignored.
    void add(uint64_t key, int level, uint32_t colour);
    /// Closes every open node and returns the finished buffer (8-byte words).
    Buffer finish();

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

/// A tree's words wherever they live: a buffer the volume owns, or the
/// payload of a mapped .mxo file (8-byte aligned: the header is 104 bytes).
struct OctreeWords {
    const uint64_t* data = nullptr;
    size_t size = 0; ///< in words
    OctreeWords() = default;
    OctreeWords(const uint64_t* d, size_t n) : data(d), size(n) {}
    template <class Allocator>
    OctreeWords(const std::vector<uint64_t, Allocator>& v) // NOLINT: implicit on purpose
        : data(v.data()), size(v.size())
    {}
    size_t bytes() const { return size * sizeof(uint64_t); }
};

/// The header at the start of a buffer.
inline const OctreeHeader& headerOf(OctreeWords buffer)
{
    return *reinterpret_cast<const OctreeHeader*>(buffer.data);
}

/// A view over a buffer held in host memory.
inline OctreeView viewOf(OctreeWords buffer, int lodLevel = 0)
{
    return OctreeView::over(reinterpret_cast<const uint8_t*>(buffer.data), headerOf(buffer), lodLevel);
}

/// An empty tree's buffer.
Buffer emptyBuffer(int depth, const Coord& origin);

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

namespace bulk {

/// A cell of one level during the bulk build: its prefix at that level
/// (key >> 3*level), its colour, and whether it is a node or a uniform leaf.
struct LevelCell {
    uint64_t prefix;
    uint32_t colour;
    bool isNode;
};

/// Levels 2..toLevel from the level-1 cells in `cells` (replaced by the cells
/// of toLevel); nodes go to levels[L].
void buildLevelsFromCells(int fromLevel, int toLevel, std::vector<LevelCell>& cells, std::vector<LevelArrays>& levels);

/// Level 1 from the sorted voxels [begin, end): the hot loop, reading voxels
/// through the accessors without making a cell record per voxel.
template <class KeyAt, class ColourAt>
void buildLevelOne(size_t begin, size_t end, KeyAt keyAt, ColourAt colourAt, LevelArrays& out,
                   std::vector<LevelCell>& cells)
{
    cells.reserve((end - begin) / 3 + 8);
    size_t i = begin;
    while (i < end) {
        const uint64_t parent = keyAt(i) >> 3;
        uint8_t mask = 0;
        uint32_t colours[8];
        uint32_t sum[4] = {0, 0, 0, 0};
        uint32_t n = 0;
        for (; i < end && (keyAt(i) >> 3) == parent; ++i) {
            const int c = int(keyAt(i) & 7u);
            const uint32_t col = colourAt(i);
            mask |= uint8_t(1u << c);
            colours[n++] = col;
            colour_math::accumulate(sum, col);
        }
        bool uniform = mask == 0xffu;
        for (uint32_t k = 1; uniform && k < 8; ++k) uniform = colours[k] == colours[0];
        if (uniform) {
            cells.push_back({parent, colours[0], false});
            continue;
        }
        const uint32_t agg = colour_math::averageColour(sum, n);
        out.internalMasks.push_back(0);
        out.leafMasks.push_back(mask);
        out.nodeColours.push_back(agg);
        out.leafColours.insert(out.leafColours.end(), colours, colours + n); // ascending child order
        cells.push_back({parent, agg, true});
    }
}

} // namespace bulk

/// The levels 1..top of one key range built alone.  Subtrees of `top`
/// levels over disjoint key ranges are independent: their level arrays taken
/// in key order are exactly what one sequential pass over all the voxels
/// makes, so they can be built in parallel (or one chunk at a time) and the
/// buffer is the same for every split.
struct Subtree {
    std::vector<LevelArrays> levels;    ///< index = level, 1..top (none for a range never built)
    std::vector<bulk::LevelCell> cells; ///< the range's cells at level `top`, in key order
};

/// Builds `out` from the sorted voxels [begin, end) (all of them under one
/// or more whole cubes of 2^top voxels that no other range shares).
template <class KeyAt, class ColourAt>
void buildSubtree(int top, size_t begin, size_t end, KeyAt keyAt, ColourAt colourAt, Subtree& out)
{
    out.levels.assign(size_t(top) + 1, LevelArrays{});
    out.cells.clear();
    if (begin == end) return;
    bulk::buildLevelOne(begin, end, keyAt, colourAt, out.levels[1], out.cells);
    bulk::buildLevelsFromCells(2, top, out.cells, out.levels);
}

/// The buffer of a tree whose levels 1..top are `parts` (in key order): the
/// levels above are built from the parts' top cells.  `root` brings the
/// voxel count and bounds; the rest of it is filled in here.
/// The parts are consumed.
Buffer assembleFromSubtrees(int depth, const Coord& origin, int top, std::vector<Subtree>& parts, RootState root);

template <class KeyAt, class ColourAt>
Buffer buildFromSortedVoxels(int depth, const Coord& origin, size_t count, KeyAt keyAt, ColourAt colourAt,
                             const int32_t boundsMin[3], const int32_t boundsMax[3])
{
    RootState root;
    root.voxels = count;
    for (int a = 0; a < 3; ++a) {
        root.boundsMin[a] = boundsMin[a];
        root.boundsMax[a] = boundsMax[a];
    }
    // The lower levels in parallel, as subtrees of `split` levels; the few
    // levels above follow serially.
    const int split = std::max(1, depth - 3);
    const size_t kMinVoxelsPerChunk = size_t(1) << 16;
    const size_t chunks = depth - 3 >= 1 ? std::max<size_t>(1, std::min<size_t>(64, count / kMinVoxelsPerChunk)) : 1;
    // Chunk boundaries: equal shares moved forward to the next subtree edge.
    std::vector<size_t> bounds{0};
    const int shift = 3 * split;
    for (size_t c = 1; c < chunks; ++c) {
        size_t b = std::max(bounds.back(), count * c / chunks);
        while (b > 0 && b < count && (keyAt(b) >> shift) == (keyAt(b - 1) >> shift)) ++b;
        bounds.push_back(b);
    }
    bounds.push_back(count);
    std::vector<Subtree> parts(chunks);
    tbb::parallel_for(size_t(0), chunks,
                      [&](size_t c) { buildSubtree(split, bounds[c], bounds[c + 1], keyAt, colourAt, parts[c]); });
    return assembleFromSubtrees(depth, origin, split, parts, root);
}

} // namespace vdbvox::octree
