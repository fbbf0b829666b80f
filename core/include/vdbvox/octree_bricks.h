// octree_bricks.h — the octree view's voxel occupancy bricks, built per frame.
//
// Runs on: host.  Flattens the bottom three levels of the MX octree: for every
// level-3 node, the 512-bit occupancy of its 8^3 voxels (OctreeView::
// brickMasks).  Walks for first-hit and shadow rays then stop at level 3 and
// marchCells() crosses the node with the dense DDA and one bit test per voxel
// instead of a descent and a cell step per empty cell; colours still come
// from the octree (OctreeView::brickColour).  The octree is unchanged: the
// bricks are derived data, 64 bytes per level-3 node, rebuilt per frame.
#pragma once

#include "vdbvox/views/octree_view.h"

#include <cstdint>
#include <vector>

namespace vdbvox {

/// The masks of every level-3 node of `view`, in node order; empty when the
/// tree has no level 3 (depth < 3, empty, or one uniform root).
std::vector<uint64_t> buildOctreeBricks(const OctreeView& view);

} // namespace vdbvox
