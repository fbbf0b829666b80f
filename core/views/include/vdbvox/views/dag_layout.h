// views/dag_layout.h — the byte layout of the sparse voxel DAG buffer.
//
// Runs on: host and device.  Plain structs, trivially copyable: like the MX
// octree (octree_layout.h) the DAG is one contiguous, pointer-free buffer,
// and these structs are its header and per-level records.  Shared by the
// render view (dag_view.h), the builder and the .svdag format (dag_backend/),
// which validates every field before a view is made over a file's bytes.
//
// What is stored (see docs/ARCHITECTURE.md, "Sparse voxel DAG"):
//  - the cells of the minimal MX octree of the voxels — uniform cubes of one
//    colour, the same cells the octree backend renders — so images are the
//    octree's bit for bit;
//  - their *geometry* as a DAG: a node at level L (edge 2^L voxels) has an
//    internal-child mask and a leaf-child mask like an octree node, and
//    identical subtrees (same masks, same children) are stored once and
//    referenced from every parent that has them (Kämpe et al. 2013);
//  - their *colours* apart, one entry per cell in depth-first Morton order
//    (the cell's rank), compressed losslessly (palette + per-block indices).
//    A node carries the number of cells below it, so a walk sums its way to
//    a cell's rank on the way down (Dado et al. 2016).
//
// Geometry (format 2: compact references; see docs/ARCHITECTURE.md for the
// measured reasons):
//  - level 2 (4^3 voxels; level-1 nodes are inlined): fixed records, a
//    uint64 of voxel masks per node (byte c: the voxel mask of child slot
//    c, 0 unless the slot is an internal child), then a uint8 leaf mask per
//    node.  The internal mask is the slots with a non-zero byte.  Records
//    are sorted by how many level-3 nodes name them, most first (ties: first
//    appearance), so the popular ones get short references;
//  - levels >= 3: nodes back to back in a bit stream (uint32 words, LSB
//    first, one zero padding word after the last node), named by their bit
//    offset, in order of first appearance (depth-first Morton order):
//      internal mask (8 bits)
//      [leaf flag (1 bit), only if the level's hasLeafFlag; leaf mask
//       (8 bits) when the flag is set]
//      [cells below (countBits bits, the level's; 0 when the DAG has one
//       colour: ranks are never asked then)]
//      one class tag (tagBits bits) per internal child in slot order, then
//      one reference value per internal child, refWidths[its tag] bits
//      (tags first: a node's size is known from its head, without a walk).
//    Value 0 names the node right after the previous child's (the next
//    record at level 2, the next node of the stream above): a parent's new
//    children are laid out in a row, so most references cost the tag
//    alone.  Value v >= 1 names address v - 1 (a level-2 record index or a
//    bit offset).  The first child never takes value 0.
// A level's classes (1, 2 or 4 widths, ascending, at most 32 bits) are the
// ones that make its references smallest, chosen by the builder; the tag
// names the narrowest class that holds the value.
// A level-2 node's cell count is popcount(leaf mask) + popcount(voxel masks).
//
// Colours: a palette of the distinct colours (ascending), and when it has
// more than one, one 64-bit descriptor per block of kDagColourBlock ranks
// pointing into a bit stream (uint32 words, LSB first):
//   bits  0..39  bit offset of the block's data in the stream
//   bits 40..45  index width w (bits per entry)
//   bits 46..52  local palette size - 1 (local mode)
//   bit  53      direct mode: the entries are palette indices of width
//                paletteBits; otherwise the data is the local palette
//                (n palette indices of paletteBits each) then one local
//                index of w bits per entry.  w = 0: every entry is local 0.
#pragma once

#include "vdbvox/base/platform.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// Deepest DAG the layout addresses (as the octree: 2^20 voxels per axis).
constexpr int kDagMaxDepth = 20;
/// Shallowest: the root is at least a level-2 node (level 1 is inlined).
constexpr int kDagMinDepth = 2;
/// Ranks per colour block.
constexpr uint32_t kDagColourBlock = 64;
/// Reference classes a level may use, and the widest reference value.
constexpr int kDagMaxRefClasses = 4;
constexpr int kDagMaxRefWidth = 32;

/// Where one level's node pool lives, how its nodes are coded, and what
/// sharing did to it.
struct DagLevel {
    uint64_t nodesOffset; ///< byte offset of the pool (level 2: records; above: the bit stream)
    uint64_t poolBits;    ///< levels >= 3: bits of nodes in the stream (0: no pool)
    uint64_t instances;   ///< nodes of the tree before sharing (the octree's count at this level)
    uint32_t nodeCount;   ///< distinct nodes (after sharing); level 1: distinct voxel masks
    uint8_t countBits;    ///< width of each node's cell count (0: not stored)
    uint8_t hasLeafFlag;  ///< 1: each node carries a leaf flag (some node of the level has leaf children)
    uint8_t tagBits;      ///< 0, 1 or 2: 1, 2 or 4 reference classes
    uint8_t reserved;
    uint8_t refWidths[kDagMaxRefClasses]; ///< class widths, ascending; unused classes 0
    uint32_t reserved2;
};
static_assert(sizeof(DagLevel) == 40);

/// Words of a level's bit stream (its nodes, rounded up, + the padding word).
VDBVOX_HOSTDEV constexpr uint64_t dagStreamWords(uint64_t poolBits)
{
    return poolBits == 0 ? 0 : (poolBits + 31) / 32 + 1;
}

/// Bytes of level 2's records: the voxel masks, then the leaf masks padded to 8.
VDBVOX_HOSTDEV constexpr uint64_t dagLevel2Bytes(uint64_t nodeCount)
{
    return 8 * nodeCount + (nodeCount + 7) / 8 * 8;
}

/// The colour section.
struct DagColours {
    uint64_t paletteOffset; ///< uint32_t[paletteCount], ascending, none empty
    uint32_t paletteCount;
    uint32_t paletteBits;  ///< ceil(log2(paletteCount)); 0 for one colour
    uint64_t blocksOffset; ///< uint64_t[blockCount] descriptors (0 blocks with one colour)
    uint64_t blockCount;
    uint64_t streamOffset; ///< uint32_t[streamWords], the last one padding
    uint64_t streamWords;
};
static_assert(sizeof(DagColours) == 48);

enum DagFlags : uint32_t {
    kDagEmpty = 1u << 0,      ///< no voxel at all
    kDagRootIsLeaf = 1u << 1, ///< the whole cube is one colour (rootColour)
};

/// Fields of a colour block descriptor (header comment).
struct DagBlock {
    static constexpr uint64_t kOffsetMask = (uint64_t(1) << 40) - 1;
    static constexpr int kWidthShift = 40;
    static constexpr int kLocalShift = 46;
    static constexpr uint64_t kDirect = uint64_t(1) << 53;
};

/// The first bytes of the buffer; the root is the first node of level depth.
struct DagHeader {
    uint32_t depth;
    uint32_t flags;
    int32_t origin[3];
    uint32_t rootColour;
    int32_t boundsMin[3];
    int32_t boundsMax[3];
    uint64_t activeVoxels;
    uint64_t bufferBytes;
    uint64_t cellCount; ///< colour entries: the uniform cells of the MX octree
    DagColours colours;
    DagLevel levels[kDagMaxDepth + 1];
};
static_assert(sizeof(DagHeader) % 8 == 0);
static_assert(std::is_trivially_copyable_v<DagHeader>);

} // namespace vdbvox
