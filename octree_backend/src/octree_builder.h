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
    struct LevelOut {
        std::vector<uint8_t> internalMasks;
        std::vector<uint8_t> leafMasks;
        std::vector<uint32_t> nodeColours;
        std::vector<uint32_t> leafColours;
    };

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

} // namespace vdbvox::octree
