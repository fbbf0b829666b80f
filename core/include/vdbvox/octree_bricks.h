// octree_bricks.h — the octree view's per-frame render acceleration: voxel
// occupancy bricks below level 3 and a cube table above it.
//
// Runs on: host.  Flattens the bottom three levels of the MX octree: for every
// level-3 node, the 512-bit occupancy of its 8^3 voxels (OctreeView::
// brickMasks).  Walks for first-hit and shadow rays then stop at level 3 and
// marchCells() crosses the node with the dense DDA and one bit test per voxel
// instead of a descent and a cell step per empty cell; colours still come
// from the octree (OctreeView::brickColour).  The cube table answers the
// levels above 3 in one load per 8^3 cube.  The octree is unchanged: both are
// derived data (64 bytes per level-3 node, 5 bytes per cube), rebuilt per frame.
#pragma once

#include "vdbvox/views/octree_view.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vdbvox {

/// The masks of every level-3 node of `view`, in node order; empty when the
/// tree has no level 3 (depth < 3, empty, or one uniform root) or more than
/// kMaxBrickNodes of them.
std::vector<uint64_t> buildOctreeBricks(const OctreeView& view);
/// Most level-3 nodes that get bricks (8 MiB of masks).  Built per frame,
/// more cost more than they save: the bunny at 2048^3 (240 K nodes, 15 MiB)
/// rendered slower with them than without.
constexpr uint32_t kMaxBrickNodes = uint32_t(1) << 17;

/// The octree above level 3 as a dense table of its cubes (OctreeCubeTable),
/// over the active bounds plus one cube around them.
class OctreeCubeTableData {
public:
    /// Empty (disabled) for trees of depth <= 3, empty trees, a uniform root,
    /// or bounds of more than kMaxCubes cubes.
    static OctreeCubeTableData build(const OctreeView& view);
    bool enabled() const { return !mKind.empty(); }
    /// Valid while this object lives and is not moved.
    OctreeCubeTable view() const;
    size_t bytes() const { return mKind.size() + mValue.size() * sizeof(uint32_t); }
    /// 5 bytes each: 20 MiB.  Beyond it (bounds over ~1300^3) building the
    /// table per frame costs more than it saves (measured at 2048^3: +85 ms).
    static constexpr int64_t kMaxCubes = int64_t(1) << 22;

private:
    std::vector<uint32_t> mValue;
    std::vector<uint8_t> mKind;
    int32_t mOrigin[3] = {0, 0, 0};
    int32_t mDims[3] = {0, 0, 0};
};

} // namespace vdbvox
