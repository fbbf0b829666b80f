// views/octree_view.h — the MX octree's render view over its buffer.
//
// Runs on: host and device.  The buffer's layout is views/octree_layout.h:
// the same bytes are the in-memory structure, the .mxo payload and the device
// copy (uploaded with one memcpy).  The octree backend (octree_backend/)
// builds, edits and validates it; this header only reads it.
//
// Besides the buffer, a view may carry two pieces of derived render
// acceleration, both owned elsewhere (render/accel/octree_acceleration.h) and
// both optional: occupancy bricks of the level-3 nodes and a table of the
// tree above level 3.  Walks use them when present; the cells, spans and
// images are the same either way.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/platform.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/views/brick_march.h"
#include "vdbvox/views/cell_march.h"
#include "vdbvox/views/octree_layout.h"
#include "vdbvox/views/span.h"
#include "vdbvox/base/voxel.h"

#include <cfloat>
#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// Level of the nodes a render view may flatten into 8^3-voxel occupancy
/// bricks: 512 bits, eight words, word z holding bit x + 8y.
constexpr int kOctreeBrickLevel = 3;
constexpr int kOctreeBrickWords = 8;

/// The voxel occupancy of every level-3 node, kOctreeBrickWords words per
/// node in node order (the device view of render/accel's OctreeBricks).
struct OctreeBricksView {
    const uint64_t* masks = nullptr;

    VDBVOX_HOSTDEV bool enabled() const { return masks != nullptr; }
    /// Whether voxel `rel` (0..7 per axis) of level-3 node `node` is occupied.
    VDBVOX_HOSTDEV bool occupied(uint32_t node, const int32_t rel[3]) const
    {
        const uint64_t word = masks[uint64_t(node) * kOctreeBrickWords + uint64_t(rel[2])];
        return ((word >> (rel[0] + 8 * rel[1])) & 1u) != 0u;
    }
};

/// The octree above level 3 as a table of its 8^3 cubes (the device view of
/// render/accel's OctreeCubeTable): for every cube (a level-3 region, aligned
/// to the tree) either its level-3 node (kind kCubeNode) or the maximal
/// uniform or empty cell containing it (kind = its log2 size, value = its
/// colour, 0 empty) — what a descent from the root would find, in one load.
struct OctreeCubeTableView {
    static constexpr uint8_t kCubeNode = 0x80;
    const uint32_t* value = nullptr; ///< per cube, dims[0] fastest: node index or colour
    const uint8_t* kind = nullptr;
    int32_t origin[3] = {0, 0, 0}; ///< voxel at the corner of cube (0,0,0)
    int32_t dims[3] = {0, 0, 0};

    VDBVOX_HOSTDEV bool enabled() const { return kind != nullptr; }
};
static_assert(std::is_trivially_copyable_v<OctreeBricksView>);
static_assert(std::is_trivially_copyable_v<OctreeCubeTableView>);

struct OctreeView {
    const uint8_t* base = nullptr; ///< start of the buffer (host or device memory)
    OctreeHeader header{};         ///< copy of the buffer's header (kernel-parameter friendly)
    int32_t lodLevel = 0;          ///< render cells no finer than 2^lodLevel (0: full detail)
    /// The header's voxel bounds as a box, made once per view: every ray
    /// starts by reading it, and a box rebuilt per ray on the stack costs a
    /// store-forwarding stall (its 4-byte stores read back as 8-byte loads).
    CoordBBox active;
    /// Optional derived occupancy bricks (full detail only): with them,
    /// walks for first-span visitors stop at level 3 and marchCells() crosses
    /// the node voxel by voxel with one bit test each.
    OctreeBricksView bricks;
    /// Optional derived cube table (full detail only): walks start at
    /// level 3, or at the cell the table names, instead of at the root.
    OctreeCubeTableView cubes;
    /// Host: the volume's stamp for this tree's content (base/content_stamp.h);
    /// 0 for a view over a caller's buffer.  Derived data is cached under it.
    uint64_t contentStamp = 0;

    /// The view of a buffer at `base` whose header is `h`.
    static VDBVOX_HOSTDEV OctreeView over(const uint8_t* base, const OctreeHeader& h, int lodLevel = 0)
    {
        OctreeView v;
        v.base = base;
        v.header = h;
        v.lodLevel = lodLevel;
        if (!(h.flags & kOctreeEmpty))
            v.active = CoordBBox(Coord(h.boundsMin[0], h.boundsMin[1], h.boundsMin[2]),
                                 Coord(h.boundsMax[0], h.boundsMax[1], h.boundsMax[2]));
        return v;
    }

    /// The one buffer the view reads: pointer-free, so its upload is one copy.
    /// (The optional derived bricks and cube table are not part of it.)
    VDBVOX_HOSTDEV const void* buffer() const { return base; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return header.bufferBytes; }
    /// The same view over a copy of buffer() elsewhere (device memory),
    /// without the host-side bricks and cube table.
    VDBVOX_HOSTDEV OctreeView withBuffer(const void* p) const
    {
        OctreeView v = *this;
        v.base = static_cast<const uint8_t*>(p);
        v.bricks = OctreeBricksView();
        v.cubes = OctreeCubeTableView();
        return v;
    }

    VDBVOX_HOSTDEV const CoordBBox& bounds() const { return active; }

    VDBVOX_HOSTDEV const OctreeGroup& group(int level, uint32_t node) const
    {
        return reinterpret_cast<const OctreeGroup*>(base + header.levels[level].groupsOffset)[node >> 3];
    }
    VDBVOX_HOSTDEV uint32_t nodeColour(int level, uint32_t node) const
    {
        return reinterpret_cast<const uint32_t*>(base + header.levels[level].coloursOffset)[node];
    }
    VDBVOX_HOSTDEV uint32_t leafColour(int level, uint32_t index) const
    {
        return reinterpret_cast<const uint32_t*>(base + header.levels[level].leavesOffset)[index];
    }

    /// What a child slot holds.
    enum class Child : uint8_t { Empty, Leaf, Node };
    struct ChildRef {
        Child kind;
        uint32_t index; ///< node index at level-1 (Node) or leaf colour index at `level` (Leaf)
    };
    /// Child `c` (0..7) of node `node` at `level`: one group load and one popcount.
    VDBVOX_HOSTDEV ChildRef child(int level, uint32_t node, int c) const
    {
        const OctreeGroup& g = group(level, node);
        const int bit = int(node & 7u) * 8 + c;
        const uint64_t below = (uint64_t(1) << bit) - 1;
        if ((g.internalMasks >> bit) & 1u)
            return {Child::Node, g.internalBase + uint32_t(popcount64(g.internalMasks & below))};
        if ((g.leafMasks >> bit) & 1u) return {Child::Leaf, g.leafBase + uint32_t(popcount64(g.leafMasks & below))};
        return {Child::Empty, 0};
    }

    /// All eight child slots of a node at once: the internal and leaf masks
    /// (bit c: slot c) and the indices of its first internal child (at
    /// level - 1) and first leaf colour; the other children follow in slot
    /// order, so a walk over a whole subtree loads one group per node.
    struct ChildMasks {
        uint32_t internal;
        uint32_t leaf;
        uint32_t firstNode;
        uint32_t firstLeaf;
    };
    VDBVOX_HOSTDEV ChildMasks childMasks(int level, uint32_t node) const
    {
        const OctreeGroup& g = group(level, node);
        const int shift = int(node & 7u) * 8;
        const uint64_t below = (uint64_t(1) << shift) - 1;
        return {uint32_t(g.internalMasks >> shift) & 0xffu, uint32_t(g.leafMasks >> shift) & 0xffu,
                g.internalBase + uint32_t(popcount64(g.internalMasks & below)),
                g.leafBase + uint32_t(popcount64(g.leafMasks & below))};
    }

    /// The colour of the deepest cell containing c (the thesis's getValue), honouring lodLevel.
    VDBVOX_HOSTDEV Rgba8 value(const Coord& c) const
    {
        const uint32_t flags = header.flags;
        if (flags & kOctreeEmpty) return Rgba8();
        const int32_t x = c.x - header.origin[0], y = c.y - header.origin[1], z = c.z - header.origin[2];
        const int32_t size = int32_t(1) << header.depth;
        if (x < 0 || y < 0 || z < 0 || x >= size || y >= size || z >= size) return Rgba8();
        if (flags & kOctreeRootIsLeaf) return Rgba8(header.rootColour);
        uint32_t node = 0;
        for (int level = int(header.depth); level >= 1; --level) {
            if (level <= lodLevel) return Rgba8(nodeColour(level, node));
            const int b = level - 1;
            const int ci = ((x >> b) & 1) | (((y >> b) & 1) << 1) | (((z >> b) & 1) << 2);
            const ChildRef ch = child(level, node, ci);
            if (ch.kind == Child::Empty) return Rgba8();
            if (ch.kind == Child::Leaf) return Rgba8(leafColour(level, ch.index));
            node = ch.index;
        }
        return Rgba8(); // unreachable: level-1 children are leaves
    }

    /// Colour of voxel `rel` (0..7 per axis) of level-3 node `node`: at most
    /// three child lookups below it (0: empty).
    VDBVOX_HOSTDEV uint32_t brickColour(uint32_t node, const int32_t rel[3]) const
    {
        for (int level = kOctreeBrickLevel; level >= 1; --level) {
            const int b = level - 1;
            const int ci = ((rel[0] >> b) & 1) | (((rel[1] >> b) & 1) << 1) | (((rel[2] >> b) & 1) << 2);
            const ChildRef ch = child(level, node, ci);
            if (ch.kind == Child::Empty) return 0u;
            if (ch.kind == Child::Leaf) return leafColour(level, ch.index);
            node = ch.index;
        }
        return 0u; // unreachable: level-1 children are leaves
    }

    /// Finds cells for marchCells(): descends from the deepest node on the
    /// current path that still contains the new point.  That node is the
    /// lowest common ancestor of the previous and the new voxel, the level of
    /// their highest differing coordinate bit, so walking to a neighbour never
    /// restarts from the root.
    struct Walker {
        const OctreeView& tree;
        uint32_t stack[kOctreeMaxDepth + 1];
        int level;             ///< stack[level] contains `last`
        int32_t last[3];       ///< previous voxel, relative to the cube
        int32_t gridOrigin[3]; ///< cells align to the cube's corner
        static constexpr bool kBricks = true;
        bool brick = false; ///< the last cellAt() stopped at the level-3 node stack[3]
        bool useBricks;
        bool useTable;
        /// `level` after the table answered with a whole cell: the next point
        /// lies outside it, so the next query goes to the table again.
        static constexpr int kTableCell = 31;

        /// `bricks`: stop at level-3 bricks when the view has them (only for
        /// visitors that stop at the first span: see StopsAtFirstSpan).
        VDBVOX_HOSTDEV explicit Walker(const OctreeView& t, bool bricks = false)
            : tree(t), level(int(t.header.depth)),
              useBricks(bricks && t.bricks.enabled() && t.lodLevel == 0 && int(t.header.depth) >= kOctreeBrickLevel &&
                        !(t.header.flags & kOctreeRootIsLeaf)),
              useTable(t.cubes.enabled() && t.lodLevel == 0 && int(t.header.depth) > kOctreeBrickLevel &&
                       !(t.header.flags & kOctreeRootIsLeaf))
        {
            stack[level] = 0;
            last[0] = last[1] = last[2] = 0;
            for (int a = 0; a < 3; ++a) gridOrigin[a] = t.header.origin[a];
        }

        VDBVOX_HOSTDEV uint32_t cellAt(const int32_t pAbs[3], int& log2Size)
        {
            const OctreeHeader& h = tree.header;
            const int depth = int(h.depth);
            if (h.flags & kOctreeRootIsLeaf) {
                log2Size = depth;
                return h.rootColour;
            }
            const int32_t p[3] = {pAbs[0] - h.origin[0], pAbs[1] - h.origin[1], pAbs[2] - h.origin[2]};
            const uint32_t diff = uint32_t((p[0] ^ last[0]) | (p[1] ^ last[1]) | (p[2] ^ last[2]));
            const int top = bitWidth32(diff); // highest differing bit + 1
            if (top > level) level = top;
            last[0] = p[0];
            last[1] = p[1];
            last[2] = p[2];
            brick = false;
            if (useTable && level > kOctreeBrickLevel) {
                // Above level 3 the table answers in one load.
                const OctreeCubeTableView& t = tree.cubes;
                int32_t c[3];
                bool inside = true;
                for (int a = 0; a < 3; ++a) {
                    const int32_t v = pAbs[a] - t.origin[a];
                    c[a] = v >> kOctreeBrickLevel;
                    inside = inside && v >= 0 && c[a] < t.dims[a];
                }
                if (inside) {
                    const int64_t i = (int64_t(c[2]) * t.dims[1] + c[1]) * t.dims[0] + c[0];
                    const uint8_t kind = t.kind[i];
                    if (kind & OctreeCubeTableView::kCubeNode) {
                        stack[kOctreeBrickLevel] = t.value[i];
                        level = kOctreeBrickLevel;
                    } else {
                        log2Size = kind;
                        level = kTableCell;
                        return t.value[i];
                    }
                } else {
                    level = depth; // not covered (cannot happen inside the bounds): from the root
                    stack[depth] = 0;
                }
            }
            while (true) {
                if (useBricks && level == kOctreeBrickLevel) {
                    brick = true;
                    log2Size = kOctreeBrickLevel;
                    return 0u;
                }
                if (level <= tree.lodLevel) {
                    log2Size = level;
                    return tree.nodeColour(level, stack[level]);
                }
                const int b = level - 1;
                const int ci = ((p[0] >> b) & 1) | (((p[1] >> b) & 1) << 1) | (((p[2] >> b) & 1) << 2);
                const ChildRef ch = tree.child(level, stack[level], ci);
                if (ch.kind == Child::Node) {
                    stack[level - 1] = ch.index;
                    --level;
                    continue;
                }
                log2Size = b;
                return ch.kind == Child::Leaf ? tree.leafColour(level, ch.index) : 0u;
            }
        }

        /// Voxel `rel` (0..7 per axis) of the brick the last cellAt() stopped at.
        VDBVOX_HOSTDEV uint32_t brickVoxel(const int32_t rel[3]) const
        {
            const uint32_t node = stack[kOctreeBrickLevel];
            return tree.bricks.occupied(node, rel) ? tree.brickColour(node, rel) : 0u;
        }
    };

    /// The cube table and the bricks as the grid of marchBrickGrid()
    /// (brick_march.h): a level-3 node is a brick, its id the node index.
    struct BrickGrid {
        const OctreeView& tree;
        int32_t origin[3];
        int32_t dims[3];
        int32_t cellOrigin[3];
        VDBVOX_HOSTDEV explicit BrickGrid(const OctreeView& t) : tree(t)
        {
            for (int a = 0; a < 3; ++a) {
                origin[a] = t.cubes.origin[a];
                dims[a] = t.cubes.dims[a];
                cellOrigin[a] = t.header.origin[a];
            }
        }
        VDBVOX_HOSTDEV uint8_t kind(int64_t cube) const { return tree.cubes.kind[cube]; }
        VDBVOX_HOSTDEV uint32_t value(int64_t cube) const { return tree.cubes.value[cube]; }
        VDBVOX_HOSTDEV bool occupied(uint32_t node, const int32_t rel[3]) const
        {
            return tree.bricks.occupied(node, rel);
        }
        // The arrays behind kind(), value() and occupied(), for walks that load several at once.
        VDBVOX_HOSTDEV const uint8_t* kinds() const { return tree.cubes.kind; }
        VDBVOX_HOSTDEV const uint32_t* values() const { return tree.cubes.value; }
        VDBVOX_HOSTDEV const uint64_t* brickWords(uint32_t node) const
        {
            return tree.bricks.masks + uint64_t(node) * kOctreeBrickWords;
        }
        VDBVOX_HOSTDEV uint32_t colour(uint32_t node, const int32_t rel[3]) const
        {
            return tree.brickColour(node, rel);
        }
    };
    static_assert(OctreeCubeTableView::kCubeNode == kBrickCube && kOctreeBrickLevel == kBrickLog2);

    /// Whether first-span walks can take the two-level brick DDA: both the
    /// bricks and the cube table were built for this view.
    VDBVOX_HOSTDEV bool hasBrickGrid() const
    {
        return bricks.enabled() && cubes.enabled() && lodLevel == 0 && int(header.depth) > kOctreeBrickLevel &&
               !(header.flags & (kOctreeRootIsLeaf | kOctreeEmpty));
    }

    /// The brick walk of first-span marches (brick_march.h's grid concept,
    /// shared with the CPU renderer's packets): whether march() takes it, its
    /// grid, the box it walks and its step bound.
    VDBVOX_HOSTDEV bool walksBricks() const { return hasBrickGrid(); }
    VDBVOX_HOSTDEV BrickGrid brickGrid() const { return BrickGrid(*this); }
    VDBVOX_HOSTDEV const CoordBBox& marchBounds() const { return active; }
    /// Every step moves at least one voxel along one axis in the ray's
    /// direction: 3 * 2^depth steps bound any ray (a guard against bad data).
    VDBVOX_HOSTDEV uint32_t maxMarchSteps() const { return 3u * (uint32_t(1) << header.depth) + 8u; }

    /// Visits the non-empty cells along the ray, nearest first; each uniform
    /// cell (however large) is one span.  Returns the number of cells visited.
    template <class Visitor>
    VDBVOX_HOSTDEV uint32_t march(const Ray& ray, Visitor& visit) const
    {
        if (header.flags & kOctreeEmpty) return 0;
        if constexpr (StopsAtFirstSpan<Visitor>::value) {
            if (walksBricks()) return marchBrickGrid(ray, active, brickGrid(), visit, maxMarchSteps());
        }
        Walker walker(*this, StopsAtFirstSpan<Visitor>::value);
        return marchCells(ray, active, walker, visit, maxMarchSteps());
    }
};
static_assert(std::is_trivially_copyable_v<OctreeView>);

/// Host-side walk over the tree's upper levels (for building render
/// acceleration): from the root down to `stopLevel`, one visit per node.
/// `atStop(level, node, corner)` is called for each node at level
/// <= stopLevel; `cell(log2Size, corner, colour, isLeaf)` for each child slot
/// above it that is a uniform cell (isLeaf, its colour) or empty (colour 0).
/// Corners are absolute voxel coordinates.
template <class AtStop, class Cell>
void walkOctreeDownTo(const OctreeView& tree, int stopLevel, AtStop&& atStop, Cell&& cell)
{
    struct Walk {
        const OctreeView& tree;
        int stopLevel;
        AtStop& atStop;
        Cell& cell;
        void operator()(int level, uint32_t node, const int32_t corner[3]) const
        {
            if (level <= stopLevel) {
                atStop(level, node, corner);
                return;
            }
            const OctreeView::ChildMasks m = tree.childMasks(level, node);
            uint32_t nextNode = m.firstNode, nextLeaf = m.firstLeaf;
            const int32_t half = int32_t(1) << (level - 1);
            for (int c = 0; c < 8; ++c) {
                const int32_t child[3] = {corner[0] + ((c & 1) ? half : 0), corner[1] + ((c & 2) ? half : 0),
                                          corner[2] + ((c & 4) ? half : 0)};
                if (m.internal & (1u << c)) (*this)(level - 1, nextNode++, child);
                else if (m.leaf & (1u << c)) cell(level - 1, child, tree.leafColour(level, nextLeaf++), true);
                else cell(level - 1, child, 0u, false);
            }
        }
    };
    const OctreeHeader& h = tree.header;
    if (h.flags & (kOctreeEmpty | kOctreeRootIsLeaf)) return;
    Walk{tree, stopLevel, atStop, cell}(int(h.depth), 0u, h.origin);
}

} // namespace vdbvox
