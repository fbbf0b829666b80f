// views/octree_layout.h — the byte layout of the MX octree buffer.
//
// Runs on: host and device.  Plain structs, trivially copyable: the layout is
// one contiguous, pointer-free buffer, and these structs are its header and
// per-level records.  Shared by the render view (octree_view.h), the
// builder and the .mxo format (octree_backend/), which validates every field
// before a view is made over a file's bytes.
//
// Layout (see docs/ARCHITECTURE.md, "MX octree"):
//  - the root covers the cube [origin, origin + 2^depth)^3; a node at level L
//    covers 2^L voxels per axis; voxels are level 0; the root is level `depth`;
//  - each level L >= 1 stores its nodes in Morton order (= breadth-first
//    order).  A node has an internal-child mask (children that are nodes) and
//    a leaf-child mask (children that are uniform cells with one colour):
//    missing children are empty.  Children of a level-1 node are voxels, so
//    its internal mask is 0;
//  - masks of 8 consecutive nodes share one OctreeGroup with two prefix
//    counts, so a child's index is found with a single popcount — there are
//    no child pointers at all (Laine & Karras use popcount within a node; we
//    extend it across nodes, which removes the 32-bit child offset per node);
//  - per level: the groups, an aggregated colour per node (level of detail)
//    and the colours of its leaf children in child order, each array 8-byte
//    aligned, levels one after another after the header.
// Every internal node with eight leaf children of one colour has been merged
// into its parent, so the tree is the minimal MX octree of its voxels.
#pragma once

#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// Deepest tree the layout addresses: 2^20 voxels per axis (Morton keys keep 21 bits).
constexpr int kOctreeMaxDepth = 20;

/// Masks and prefix counts of 8 consecutive nodes of one level (24 bytes).
struct OctreeGroup {
    uint64_t internalMasks; ///< byte j: internal-child mask of node 8g+j
    uint64_t leafMasks;     ///< byte j: leaf-child mask of node 8g+j
    uint32_t internalBase;  ///< internal children of all nodes before this group
    uint32_t leafBase;      ///< leaf children of all nodes before this group
};
static_assert(sizeof(OctreeGroup) == 24);

/// Where one level's arrays live in the buffer (byte offsets from its start).
struct OctreeLevel {
    uint32_t nodeCount;
    uint32_t leafCount;
    uint64_t groupsOffset;  ///< OctreeGroup[ceil(nodeCount / 8)]
    uint64_t coloursOffset; ///< uint32_t[nodeCount] aggregated colour per node
    uint64_t leavesOffset;  ///< uint32_t[leafCount] colours of the leaf children
};
static_assert(sizeof(OctreeLevel) == 32);

/// Flags of OctreeHeader.
enum OctreeFlags : uint32_t {
    kOctreeEmpty = 1u << 0,      ///< no voxel at all
    kOctreeRootIsLeaf = 1u << 1, ///< the whole cube is one colour (rootColour)
};

/// The first bytes of the buffer.  levels[L] is used for 1 <= L <= depth.
struct OctreeHeader {
    uint32_t depth;
    uint32_t flags;
    int32_t origin[3];
    uint32_t rootColour;
    int32_t boundsMin[3];
    int32_t boundsMax[3];
    uint64_t activeVoxels;
    uint64_t bufferBytes;
    OctreeLevel levels[kOctreeMaxDepth + 1];
};
static_assert(sizeof(OctreeHeader) % 8 == 0);
static_assert(std::is_trivially_copyable_v<OctreeHeader>);

} // namespace vdbvox
