// views/dag_view.h — the sparse voxel DAG's render view over its buffer.
//
// Runs on: host and device.  The buffer's layout is views/dag_layout.h: the
// same bytes are the in-memory structure, the .svdag payload and the device
// copy (one memcpy).  The DAG backend (dag_backend/) builds and validates
// it; this header only reads it.
//
// A walk descends the shared geometry exactly as the octree view descends
// its tree — the cells are the same, so marchCells() reports the same spans —
// but a node does not know where it sits (it may sit in many places), so a
// cell's colour index is its rank: the cells before it in depth-first Morton
// order.  The walker keeps the rank of every node on its path and computes
// them lazily: an empty cell (most cells a ray crosses) costs no rank at all,
// and a non-empty one sums the cell counts of the earlier siblings only from
// the deepest node whose rank is still known.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/platform.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/base/voxel.h"
#include "vdbvox/views/brick_march.h"
#include "vdbvox/views/cell_march.h"
#include "vdbvox/views/dag_layout.h"
#include "vdbvox/views/span.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// Level of the nodes a frame flattens into 8^3 occupancy bricks (as the octree's).
constexpr int kDagBrickLevel = 3;

/// One place of the tree a level-3 node sits in (a node of a cube of the
/// brick grid): the node, its brick and the rank of its first cell.
struct DagCubeInstance {
    uint32_t nodeOffset; ///< bit offset in level 3's stream
    uint32_t brick;      ///< index of the node's occupancy brick
    uint64_t rank;
};

/// The derived brick grid of a DAG view (render/accel's DagBrickGrid owns
/// it): for every 8^3 cube of the bounds either a level-3 instance (kind
/// kBrickCube, value = instance index) or the maximal uniform or empty cell
/// containing it (kind = log2 size, value = colour, 0 empty), and one
/// occupancy brick per distinct level-3 node — shared like the nodes.
struct DagBrickGridView {
    const uint32_t* value = nullptr;
    const uint8_t* kind = nullptr;
    const uint64_t* brickMasks = nullptr; ///< 8 words per brick, word z holding bit x + 8y
    const DagCubeInstance* instances = nullptr;
    int32_t origin[3] = {0, 0, 0};
    int32_t dims[3] = {0, 0, 0};

    VDBVOX_HOSTDEV bool enabled() const { return kind != nullptr; }
};
static_assert(std::is_trivially_copyable_v<DagBrickGridView>);

/// The lowest set bit's index of a non-zero mask.
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE int lowestSlot(uint32_t m)
{
    return popcount64((m & (0u - m)) - 1u);
}

/// A node of the view's upper levels, decoded once per content (render/accel's
/// DagTopTable owns them): masks, cell count and its children — indices
/// into the table above the table's lowest level, addresses one level down
/// at it.  Host only, like the brick grid.
struct DagTopNode {
    uint32_t internal;
    uint32_t leaf;
    uint64_t cells;
    uint32_t child[8];
};

/// The decoded upper levels: levels lowest..depth, every node of each, level
/// L's nodes from first[L] on in pool order.
struct DagTopView {
    const DagTopNode* nodes = nullptr;
    int32_t lowest = 0;
    uint32_t first[kDagMaxDepth + 1] = {};

    VDBVOX_HOSTDEV bool covers(int level) const { return nodes != nullptr && level >= lowest; }
};
static_assert(std::is_trivially_copyable_v<DagTopView>);

struct DagView {
    const uint8_t* base = nullptr; ///< start of the buffer (host or device memory)
    DagHeader header{};            ///< copy of the buffer's header
    int32_t lodLevel = 0;          ///< render cells no finer than 2^lodLevel (0: full detail)
    CoordBBox active;              ///< the header's voxel bounds as a box (see OctreeView::active)
    /// Optional derived brick grid (full detail only): first-span walks
    /// take the two-level brick DDA (brick_march.h) through it.
    DagBrickGridView grid;
    /// Optional derived decoded upper levels: walks read them instead of
    /// the bit streams (the walk restarts at the root for every ray).
    DagTopView top;
    /// Host: the volume's stamp for this DAG's content (base/content_stamp.h);
    /// 0 for a view over a caller's buffer.  Derived data is cached under it.
    uint64_t contentStamp = 0;

    static VDBVOX_HOSTDEV DagView over(const uint8_t* base, const DagHeader& h, int lodLevel = 0)
    {
        DagView v;
        v.base = base;
        v.header = h;
        v.lodLevel = lodLevel;
        if (!(h.flags & kDagEmpty))
            v.active = CoordBBox(Coord(h.boundsMin[0], h.boundsMin[1], h.boundsMin[2]),
                                 Coord(h.boundsMax[0], h.boundsMax[1], h.boundsMax[2]));
        return v;
    }

    VDBVOX_HOSTDEV const void* buffer() const { return base; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return header.bufferBytes; }
    /// The same view over a copy of buffer() elsewhere (device memory),
    /// without the host-side brick grid.
    VDBVOX_HOSTDEV DagView withBuffer(const void* p) const
    {
        DagView v = *this;
        v.base = static_cast<const uint8_t*>(p);
        v.grid = DagBrickGridView();
        v.top = DagTopView();
        return v;
    }
    VDBVOX_HOSTDEV const CoordBBox& bounds() const { return active; }

    // --- geometry -------------------------------------------------------

    /// A node of level >= 2, decoded: its masks, its cell count (level 2
    /// always; above only when the DAG stores counts, i.e. ranks matter)
    /// and the bit where its references start (levels >= 3).
    struct Node {
        uint32_t internal = 0;
        uint32_t leaf = 0;
        uint64_t cells = 0;
        uint32_t tags = 0;   ///< the references' class tags, first in the low bits
        uint32_t refsAt = 0; ///< bit of the first reference's value
    };
    /// Where a walk over a node's references stands: the next value's bit
    /// and the tags still to come.
    struct RefCursor {
        uint32_t at;
        uint32_t tags;
    };
    static VDBVOX_HOSTDEV RefCursor refsOf(const Node& n) { return RefCursor{n.refsAt, n.tags}; }

    /// Whether cells have distinct colours, so ranks must be computed.
    VDBVOX_HOSTDEV bool ranked() const { return header.colours.blockCount != 0; }

    /// `width` (0..32) bits at bit `bit` of level `level`'s stream (whose
    /// padding word makes word w + 1 readable for every bit of its nodes).
    VDBVOX_HOSTDEV uint32_t bits(int level, uint64_t bit, uint32_t width) const
    {
        if (width == 0) return 0u;
        const uint32_t* s = reinterpret_cast<const uint32_t*>(base + header.levels[level].nodesOffset);
        const uint64_t w = bit >> 5;
        const uint64_t pair = uint64_t(s[w]) | (uint64_t(s[w + 1]) << 32);
        return uint32_t((pair >> (bit & 31u)) & ((uint64_t(1) << width) - 1u));
    }
    /// Level 2: the voxel masks of record `index`, byte c for slot c.
    VDBVOX_HOSTDEV uint64_t level2Masks(uint32_t index) const
    {
        return reinterpret_cast<const uint64_t*>(base + header.levels[2].nodesOffset)[index];
    }
    VDBVOX_HOSTDEV uint32_t level2Leaf(uint32_t index) const
    {
        const DagLevel& l = header.levels[2];
        return (base + l.nodesOffset + 8 * uint64_t(l.nodeCount))[index];
    }
    /// The internal mask of a level-2 record: the slots with voxels.
    static VDBVOX_HOSTDEV uint32_t internalOf(uint64_t voxelMasks)
    {
        uint32_t m = 0;
        for (int c = 0; c < 8; ++c)
            if ((voxelMasks >> (8 * c)) & 0xffu) m |= 1u << c;
        return m;
    }

    /// The node at `address` of `level` (a record index at level 2, a bit
    /// offset above).
    VDBVOX_HOSTDEV Node decode(int level, uint32_t address) const
    {
        Node n;
        if (level == 2) {
            const uint64_t vm = level2Masks(address);
            n.internal = internalOf(vm);
            n.leaf = level2Leaf(address);
            n.cells = uint64_t(popcount64(n.leaf) + popcount64(vm));
            return n;
        }
        const DagLevel& l = header.levels[level];
        uint64_t at = address;
        n.internal = bits(level, at, 8);
        at += 8;
        if (l.hasLeafFlag) {
            if (bits(level, at++, 1)) {
                n.leaf = bits(level, at, 8);
                at += 8;
            }
        }
        if (l.countBits > 32) {
            n.cells = uint64_t(bits(level, at, 32)) | (uint64_t(bits(level, at + 32, l.countBits - 32u)) << 32);
        } else {
            n.cells = bits(level, at, l.countBits);
        }
        at += l.countBits;
        // The tags of all references come first, so a node's size is its
        // head and the sum of its classes' widths, with no walk.
        const uint32_t tagBits = uint32_t(popcount64(n.internal)) * l.tagBits;
        n.tags = bits(level, at, tagBits);
        n.refsAt = uint32_t(at + tagBits);
        return n;
    }

    /// The next reference of a node of `level` (the cursor advanced past
    /// it): the address it names, given the previous child's address.
    VDBVOX_HOSTDEV uint32_t readChild(int level, RefCursor& cur, uint32_t previous) const
    {
        const DagLevel& l = header.levels[level];
        const uint32_t width = l.refWidths[cur.tags & ((1u << l.tagBits) - 1u)];
        cur.tags >>= l.tagBits;
        const uint32_t value = bits(level, cur.at, width);
        cur.at += width;
        return value != 0u ? value - 1u : nextAfter(level - 1, previous);
    }
    /// Bits of the node at `address` of level >= 3.
    VDBVOX_HOSTDEV uint32_t nodeBits(int level, uint32_t address) const
    {
        const DagLevel& l = header.levels[level];
        const Node n = decode(level, address);
        uint32_t end = n.refsAt, tags = n.tags;
        const uint32_t mask = (1u << l.tagBits) - 1u;
        for (uint32_t m = n.internal; m; m &= m - 1u, tags >>= l.tagBits) end += l.refWidths[tags & mask];
        return end - address;
    }
    /// The node stored right after `address` in `level`'s pool.
    VDBVOX_HOSTDEV uint32_t nextAfter(int level, uint32_t address) const
    {
        return level == 2 ? address + 1u : address + nodeBits(level, address);
    }
    /// Level >= 3: the address (in level - 1) of internal child slot c.
    VDBVOX_HOSTDEV uint32_t childAddress(int level, const Node& n, int c) const
    {
        RefCursor at = refsOf(n);
        uint32_t child = 0;
        for (uint32_t m = n.internal & ((2u << c) - 1u); m; m &= m - 1u) child = readChild(level, at, child);
        return child;
    }
    /// Level >= 3: the addresses of all internal children, out[c] for slot c
    /// (one pass over the references; other slots are left as they were).
    VDBVOX_HOSTDEV void childAddresses(int level, const Node& n, uint32_t out[8]) const
    {
        RefCursor at = refsOf(n);
        uint32_t child = 0;
        for (uint32_t m = n.internal; m; m &= m - 1u) {
            child = readChild(level, at, child);
            out[lowestSlot(m)] = child;
        }
    }
    /// Cells that come before slot c of a node of `level` (the slot's rank
    /// within the node): earlier leaf slots count one each, earlier internal
    /// slots their children's counts.  0 when ranks do not matter.
    VDBVOX_HOSTDEV uint64_t cellsBefore(int level, uint32_t address, const Node& n, int c) const
    {
        if (!ranked()) return 0u;
        const uint32_t below = (1u << c) - 1u;
        uint64_t r = uint64_t(popcount64(n.leaf & below));
        if (level == 2) return r + uint64_t(popcount64(level2Masks(address) & ((uint64_t(1) << (8 * c)) - 1u)));
        RefCursor at = refsOf(n);
        uint32_t child = 0;
        for (uint32_t m = n.internal & below; m; m &= m - 1u) {
            child = readChild(level, at, child);
            r += decode(level - 1, child).cells;
        }
        return r;
    }

    // --- colours --------------------------------------------------------

    /// `width` (0..32) bits of the colour stream at bit `bit`.
    VDBVOX_HOSTDEV uint32_t streamBits(uint64_t bit, uint32_t width) const
    {
        if (width == 0) return 0u;
        const uint32_t* s = reinterpret_cast<const uint32_t*>(base + header.colours.streamOffset);
        const uint64_t w = bit >> 5;
        // The stream ends with a padding word, so word w + 1 always exists.
        const uint64_t pair = uint64_t(s[w]) | (uint64_t(s[w + 1]) << 32);
        return uint32_t((pair >> (bit & 31u)) & ((uint64_t(1) << width) - 1u));
    }
    /// The packed colour of the cell of rank `rank`.
    VDBVOX_HOSTDEV uint32_t colourOf(uint64_t rank) const
    {
        const uint32_t* palette = reinterpret_cast<const uint32_t*>(base + header.colours.paletteOffset);
        if (header.colours.blockCount == 0) return palette[0];
        const uint64_t d =
            reinterpret_cast<const uint64_t*>(base + header.colours.blocksOffset)[rank / kDagColourBlock];
        const uint64_t at = d & DagBlock::kOffsetMask;
        const uint32_t width = uint32_t(d >> DagBlock::kWidthShift) & 63u;
        const uint32_t inBlock = uint32_t(rank % kDagColourBlock);
        const uint32_t pbits = header.colours.paletteBits;
        if (d & DagBlock::kDirect) return palette[streamBits(at + uint64_t(inBlock) * pbits, pbits)];
        const uint32_t locals = (uint32_t(d >> DagBlock::kLocalShift) & 127u) + 1u;
        const uint32_t local = streamBits(at + uint64_t(locals) * pbits + uint64_t(inBlock) * width, width);
        return palette[streamBits(at + uint64_t(local) * pbits, pbits)];
    }

    // --- queries --------------------------------------------------------

    /// The colour of the deepest cell containing c, honouring lodLevel (a
    /// truncated node shows its first cell's colour).
    VDBVOX_HOSTDEV Rgba8 value(const Coord& c) const
    {
        const uint32_t flags = header.flags;
        if (flags & kDagEmpty) return Rgba8();
        const int32_t x = c.x - header.origin[0], y = c.y - header.origin[1], z = c.z - header.origin[2];
        const int32_t size = int32_t(1) << header.depth;
        if (x < 0 || y < 0 || z < 0 || x >= size || y >= size || z >= size) return Rgba8();
        if (flags & kDagRootIsLeaf) return Rgba8(header.rootColour);
        uint32_t address = 0;
        uint64_t rank = 0;
        for (int level = int(header.depth); level >= 2; --level) {
            if (level <= lodLevel) return Rgba8(colourOf(rank));
            const Node n = decode(level, address);
            const int b = level - 1;
            const int ci = ((x >> b) & 1) | (((y >> b) & 1) << 1) | (((z >> b) & 1) << 2);
            if (n.leaf & (1u << ci)) return Rgba8(colourOf(rank + cellsBefore(level, address, n, ci)));
            if (!(n.internal & (1u << ci))) return Rgba8();
            rank += cellsBefore(level, address, n, ci);
            if (level == 2) {
                if (lodLevel >= 1) return Rgba8(colourOf(rank));
                const uint32_t mask = uint32_t(level2Masks(address) >> (8 * ci)) & 0xffu;
                const int vi = (x & 1) | ((y & 1) << 1) | ((z & 1) << 2);
                if (!(mask & (1u << vi))) return Rgba8();
                return Rgba8(colourOf(rank + uint64_t(popcount64(mask & ((1u << vi) - 1u)))));
            }
            address = childAddress(level, n, ci);
        }
        return Rgba8(); // unreachable: level 2 answers
    }

    /// Finds cells for marchCells(), descending from the lowest common
    /// ancestor of the previous and the new voxel (as OctreeView::Walker),
    /// and ranking lazily (header comment).
    struct Walker {
        const DagView& dag;
        uint32_t stack[kDagMaxDepth + 1];       ///< node address per level on the path
        Node nodes[kDagMaxDepth + 1];           ///< stack[level] decoded
        uint32_t children[kDagMaxDepth + 1][8]; ///< levels >= 3: child addresses by slot, once decoded
        uint32_t pending[kDagMaxDepth + 1];     ///< internal slots whose reference is not decoded yet
        RefCursor cursor[kDagMaxDepth + 1];     ///< the next reference to decode
        uint8_t slot[kDagMaxDepth + 1];         ///< child slot taken below stack[level]
        uint64_t rank[kDagMaxDepth + 1];        ///< rank of stack[level], valid for levels >= ranked
        int level;                              ///< stack[level] contains `last`
        int ranked;                             ///< lowest level whose rank is known
        int32_t last[3];                        ///< previous voxel, relative to the cube
        int32_t gridOrigin[3];                  ///< cells align to the cube's corner
        static constexpr bool kBricks = false;
        bool brick = false;

        VDBVOX_HOSTDEV explicit Walker(const DagView& d, bool /*bricks*/ = false)
            : dag(d), level(int(d.header.depth)), ranked(int(d.header.depth))
        {
            stack[level] = d.top.covers(level) ? d.top.first[level] : 0u;
            rank[level] = 0;
            if (!(d.header.flags & (kDagEmpty | kDagRootIsLeaf))) load(level);
            last[0] = last[1] = last[2] = 0;
            for (int a = 0; a < 3; ++a) gridOrigin[a] = d.header.origin[a];
        }

        /// Decodes stack[l] (and its children's addresses) once, when the
        /// walk arrives there: a node is read bit by bit, so the walker
        /// keeps what it read for the rays' later cells in the same node.
        VDBVOX_HOSTDEV void load(int l)
        {
            if (dag.top.covers(l)) {
                const DagTopNode& t = dag.top.nodes[stack[l]];
                nodes[l].internal = t.internal;
                nodes[l].leaf = t.leaf;
                nodes[l].cells = t.cells;
                pending[l] = 0;
                return;
            }
            nodes[l] = dag.decode(l, stack[l]);
            pending[l] = nodes[l].internal;
            cursor[l] = refsOf(nodes[l]);
        }
        /// The address of internal child slot c of stack[l] (l >= 3),
        /// decoding references in slot order only as far as c: a ray
        /// visits a few children of each node.
        VDBVOX_HOSTDEV uint32_t child(int l, int c)
        {
            if (dag.top.covers(l)) return dag.top.nodes[stack[l]].child[c];
            for (uint32_t m = pending[l] & ((2u << c) - 1u); m; m &= m - 1u) {
                const int s = lowestSlot(m);
                const uint32_t before = nodes[l].internal & ((1u << s) - 1u);
                const uint32_t previous = before ? children[l][bitWidth32(before) - 1] : 0u;
                children[l][s] = dag.readChild(l, cursor[l], previous);
            }
            pending[l] &= ~((2u << c) - 1u);
            return children[l][c];
        }
        /// Cells before slot c of stack[l], from the decoded path.
        VDBVOX_HOSTDEV uint64_t cellsBefore(int l, int c)
        {
            const Node& n = nodes[l];
            const uint32_t below = (1u << c) - 1u;
            uint64_t r = uint64_t(popcount64(n.leaf & below));
            if (l == 2) return r + uint64_t(popcount64(dag.level2Masks(stack[2]) & ((uint64_t(1) << (8 * c)) - 1u)));
            for (uint32_t m = n.internal & below; m; m &= m - 1u) {
                const uint32_t ch = child(l, lowestSlot(m));
                r += dag.top.covers(l - 1) ? dag.top.nodes[ch].cells : dag.decode(l - 1, ch).cells;
            }
            return r;
        }
        /// The rank of the first cell below slot `c` of stack[at], ranking
        /// the path down to `at` first.
        VDBVOX_HOSTDEV uint64_t rankAt(int at, int c)
        {
            if (!dag.ranked()) return 0u;
            for (; ranked > at; --ranked) {
                const int l = ranked;
                rank[l - 1] = rank[l] + cellsBefore(l, slot[l]);
            }
            return rank[at] + cellsBefore(at, c);
        }

        VDBVOX_HOSTDEV uint32_t cellAt(const int32_t pAbs[3], int& log2Size)
        {
            const DagHeader& h = dag.header;
            if (h.flags & kDagRootIsLeaf) {
                log2Size = int(h.depth);
                return h.rootColour;
            }
            const int32_t p[3] = {pAbs[0] - h.origin[0], pAbs[1] - h.origin[1], pAbs[2] - h.origin[2]};
            const uint32_t diff = uint32_t((p[0] ^ last[0]) | (p[1] ^ last[1]) | (p[2] ^ last[2]));
            const int common = bitWidth32(diff); // the lowest level holding both voxels
            if (common > level) level = common;
            if (ranked < level) ranked = level; // ranks below `level` belonged to the old path
            last[0] = p[0];
            last[1] = p[1];
            last[2] = p[2];
            while (true) {
                if (level <= dag.lodLevel) {
                    log2Size = level;
                    if (!dag.ranked()) return dag.colourOf(0);
                    if (ranked > level) (void)rankAt(level, 0);
                    return dag.colourOf(rank[level]);
                }
                const DagView::Node& n = nodes[level];
                const int b = level - 1;
                const int ci = ((p[0] >> b) & 1) | (((p[1] >> b) & 1) << 1) | (((p[2] >> b) & 1) << 2);
                if (n.leaf & (1u << ci)) {
                    log2Size = b;
                    return dag.colourOf(rankAt(level, ci));
                }
                if (!(n.internal & (1u << ci))) {
                    log2Size = b;
                    return 0u;
                }
                if (level == 2) {
                    // The child is a level-1 node: its voxel mask is inline.
                    const uint32_t mask = uint32_t(dag.level2Masks(stack[2]) >> (8 * ci)) & 0xffu;
                    if (dag.lodLevel >= 1) {
                        log2Size = 1;
                        return dag.colourOf(rankAt(2, ci));
                    }
                    const int vi = (p[0] & 1) | ((p[1] & 1) << 1) | ((p[2] & 1) << 2);
                    log2Size = 0;
                    if (!(mask & (1u << vi))) return 0u;
                    return dag.colourOf(rankAt(2, ci) + uint64_t(popcount64(mask & ((1u << vi) - 1u))));
                }
                slot[level] = uint8_t(ci);
                stack[level - 1] = child(level, ci);
                --level;
                load(level);
            }
        }

        VDBVOX_HOSTDEV uint32_t brickVoxel(const int32_t*) const { return 0u; }
    };

    /// Colour of voxel `rel` (0..7 per axis) of the level-3 node at bit
    /// `address` whose first cell has rank `rank` (0: empty).
    VDBVOX_HOSTDEV uint32_t brickColour(uint32_t address, uint64_t rank, const int32_t rel[3]) const
    {
        const Node n3 = decode(kDagBrickLevel, address);
        int ci = ((rel[0] >> 2) & 1) | (((rel[1] >> 2) & 1) << 1) | (((rel[2] >> 2) & 1) << 2);
        if (n3.leaf & (1u << ci)) return colourOf(rank + cellsBefore(3, address, n3, ci));
        if (!(n3.internal & (1u << ci))) return 0u;
        rank += cellsBefore(3, address, n3, ci);
        const uint32_t index = childAddress(3, n3, ci);
        const Node n2 = decode(2, index);
        ci = ((rel[0] >> 1) & 1) | (((rel[1] >> 1) & 1) << 1) | (((rel[2] >> 1) & 1) << 2);
        if (n2.leaf & (1u << ci)) return colourOf(rank + cellsBefore(2, index, n2, ci));
        if (!(n2.internal & (1u << ci))) return 0u;
        rank += cellsBefore(2, index, n2, ci);
        const uint32_t mask = uint32_t(level2Masks(index) >> (8 * ci)) & 0xffu;
        const int vi = (rel[0] & 1) | ((rel[1] & 1) << 1) | ((rel[2] & 1) << 2);
        if (!(mask & (1u << vi))) return 0u;
        if (!ranked()) return colourOf(0);
        return colourOf(rank + uint64_t(popcount64(mask & ((1u << vi) - 1u))));
    }

    /// The brick grid as the grid of marchBrickGrid() (brick_march.h): a
    /// level-3 instance is a brick, its id the instance index.
    struct BrickGrid {
        const DagView& dag;
        int32_t origin[3];
        int32_t dims[3];
        int32_t cellOrigin[3];
        VDBVOX_HOSTDEV explicit BrickGrid(const DagView& d) : dag(d)
        {
            for (int a = 0; a < 3; ++a) {
                origin[a] = d.grid.origin[a];
                dims[a] = d.grid.dims[a];
                cellOrigin[a] = d.header.origin[a];
            }
        }
        VDBVOX_HOSTDEV uint8_t kind(int64_t cube) const { return dag.grid.kind[cube]; }
        VDBVOX_HOSTDEV uint32_t value(int64_t cube) const { return dag.grid.value[cube]; }
        // The arrays behind kind(), value() and occupied(), for walks that load several at once.
        VDBVOX_HOSTDEV const uint8_t* kinds() const { return dag.grid.kind; }
        VDBVOX_HOSTDEV const uint32_t* values() const { return dag.grid.value; }
        VDBVOX_HOSTDEV const uint64_t* brickWords(uint32_t instance) const
        {
            return dag.grid.brickMasks + uint64_t(dag.grid.instances[instance].brick) * 8u;
        }
        VDBVOX_HOSTDEV bool occupied(uint32_t instance, const int32_t rel[3]) const
        {
            const uint64_t word =
                dag.grid.brickMasks[uint64_t(dag.grid.instances[instance].brick) * 8u + uint64_t(rel[2])];
            return ((word >> (rel[0] + 8 * rel[1])) & 1u) != 0u;
        }
        VDBVOX_HOSTDEV uint32_t colour(uint32_t instance, const int32_t rel[3]) const
        {
            const DagCubeInstance& i = dag.grid.instances[instance];
            return dag.brickColour(i.nodeOffset, i.rank, rel);
        }
    };
    static_assert(kDagBrickLevel == kBrickLog2);

    /// Whether first-span walks can take the brick DDA.
    VDBVOX_HOSTDEV bool hasBrickGrid() const
    {
        return grid.enabled() && lodLevel == 0 && int(header.depth) > kDagBrickLevel &&
               !(header.flags & (kDagRootIsLeaf | kDagEmpty));
    }

    /// The brick walk of first-span marches, as OctreeView's.
    VDBVOX_HOSTDEV bool walksBricks() const { return hasBrickGrid(); }
    VDBVOX_HOSTDEV BrickGrid brickGrid() const { return BrickGrid(*this); }
    VDBVOX_HOSTDEV const CoordBBox& marchBounds() const { return active; }
    VDBVOX_HOSTDEV uint32_t maxMarchSteps() const { return 3u * (uint32_t(1) << header.depth) + 8u; }

    /// Visits the non-empty cells along the ray, nearest first (one span per
    /// uniform cell, as the octree view).  Returns the cells visited.
    template <class Visitor>
    VDBVOX_HOSTDEV uint32_t march(const Ray& ray, Visitor& visit) const
    {
        if (header.flags & kDagEmpty) return 0;
        if constexpr (StopsAtFirstSpan<Visitor>::value) {
            if (walksBricks()) return marchBrickGrid(ray, active, brickGrid(), visit, maxMarchSteps());
        }
        Walker walker(*this);
        return marchCells(ray, active, walker, visit, maxMarchSteps());
    }
};
static_assert(std::is_trivially_copyable_v<DagView>);

} // namespace vdbvox
