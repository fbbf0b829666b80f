// dag_build.h — the sparse voxel DAG built from an MX octree, and the walk
// back from the DAG to its cells.
//
// Runs on: host (TBB).  The DAG stores the octree's own cells (layout:
// views/dag_layout.h), so it is made from a finished octree: bottom-up, level
// by level, each level's nodes hashed in parallel, identical ones found by a
// parallel radix sort of the hashes and given ids in the order they first
// appear (the octree's Morton order), so the same voxels give the same bytes.
// Colours are scattered to their ranks in parallel, a level at a time, and
// compressed apart (dag_colours.h).
#pragma once

#include "vdbvox/base/uninitialized_allocator.h"
#include "vdbvox/views/dag_view.h"
#include "vdbvox/views/octree_view.h"

#include <cstdint>
#include <functional>

namespace vdbvox::dag {

/// A DAG's buffer in 8-byte words (every node pool and array 8-byte aligned).
using Buffer = UninitializedVector<uint64_t>;

/// The DAG of the octree `tree` (depth >= kDagMinDepth; full detail).
Buffer buildFromOctree(const OctreeView& tree);
/// An empty DAG's buffer.
Buffer emptyBuffer(int depth, const Coord& origin);

/// The header at the start of a buffer, and a view over it.
inline const DagHeader& headerOf(const Buffer& b)
{
    return *reinterpret_cast<const DagHeader*>(b.data());
}
inline DagView viewOf(const Buffer& b, int lodLevel = 0)
{
    return DagView::over(reinterpret_cast<const uint8_t*>(b.data()), headerOf(b), lodLevel);
}

/// Calls fn(key, level, colour) for every cell in rank (= ascending Morton)
/// order: key is the Morton key of the cell's corner relative to the cube,
/// level its log2 edge.  The view must be valid.
void forEachCell(const DagView& view, const std::function<void(uint64_t key, int level, uint32_t colour)>& fn);

} // namespace vdbvox::dag
