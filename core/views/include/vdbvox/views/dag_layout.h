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
// Geometry nodes live in one uint32 pool per level; a child is named by the
// word offset of its node in the level below's pool (32 bits: a level of a
// 16384^3 surface holds a few million words, and the validator refuses
// pools past 2^32 words).
//  - level 2 (4^3 voxels; level-1 nodes are inlined): 3 words
//      [internal mask | leaf mask << 8] [voxel masks, 8 bytes: byte c is the
//      voxel mask of internal child c, 0 for other slots];
//  - levels 3..5: 1 + k words, k = popcount(internal mask)
//      [internal mask | leaf mask << 8 | cells below << 16]
//      [k word offsets into level L-1's pool, in slot order]
//    (a level-5 node holds at most 8^5 = 32768 cells: 16 bits suffice);
//  - level >= 6: 3 + k words
//      [internal mask | leaf mask << 8] [cells below, uint64 low, high]
//      [k word offsets].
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
/// Words of a level-2 node.
constexpr uint32_t kDagLevel2Words = 3;
/// Deepest level whose nodes keep their cell count in the mask word.
constexpr int kDagShortCountMaxLevel = 5;
/// Words before the child offsets of a node of `level` >= 3.
VDBVOX_HOSTDEV constexpr uint32_t dagFixedWords(int level)
{
    return level <= kDagShortCountMaxLevel ? 1u : 3u;
}

/// Where one level's node pool lives, and what sharing did to it.
struct DagLevel {
    uint64_t nodesOffset; ///< byte offset of the uint32 pool
    uint32_t nodeWords;   ///< words in the pool
    uint32_t nodeCount;   ///< distinct nodes (after sharing); level 1: distinct voxel masks
    uint64_t instances;   ///< nodes of the tree before sharing (the octree's count at this level)
};
static_assert(sizeof(DagLevel) == 24);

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
