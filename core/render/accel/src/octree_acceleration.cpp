// render/accel/octree_acceleration.cpp — the octree's per-frame acceleration:
// bricks, cube table, skip-grid occupancy from its nodes, and the brick
// refinement of the start-depth map (host).
#include "vdbvox/render/accel/octree_acceleration.h"

#include "brick_util.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

namespace {

/// The 2x2 voxels of nibble n (bit c: x = c & 1, y = c >> 1) as bits of one
/// brick word (x + 8y).
inline uint64_t spreadQuad(uint32_t n)
{
    return uint64_t(n & 1u) | (uint64_t((n >> 1) & 1u) << 1) | (uint64_t((n >> 2) & 1u) << 8) |
           (uint64_t((n >> 3) & 1u) << 9);
}

/// Corner (0 or half) of child slot c along each axis.
inline int slotX(int c, int half)
{
    return (c & 1) * half;
}
inline int slotY(int c, int half)
{
    return ((c >> 1) & 1) * half;
}
inline int slotZ(int c, int half)
{
    return (c >> 2) * half;
}

/// The 512-bit occupancy of level-3 node `node`, visiting only its children.
void brickMask(const OctreeView& v, uint32_t node, uint64_t* words)
{
    const OctreeView::ChildMasks n3 = v.childMasks(3, node);
    uint32_t leaf3 = n3.firstLeaf, next2 = n3.firstNode;
    for (int c2 = 0; c2 < 8; ++c2) {
        const int x2 = slotX(c2, 4), y2 = slotY(c2, 4), z2 = slotZ(c2, 4);
        if (n3.leaf & (1u << c2)) {
            if ((v.leafColour(3, leaf3++) & 0xffu) != 0u) fillBrickBits(words, x2, y2, z2, 4);
            continue;
        }
        if (!(n3.internal & (1u << c2))) continue;
        const OctreeView::ChildMasks n2 = v.childMasks(2, next2++);
        uint32_t leaf2 = n2.firstLeaf, next1 = n2.firstNode;
        for (int c1 = 0; c1 < 8; ++c1) {
            const int x1 = x2 + slotX(c1, 2), y1 = y2 + slotY(c1, 2), z1 = z2 + slotZ(c1, 2);
            if (n2.leaf & (1u << c1)) {
                if ((v.leafColour(2, leaf2++) & 0xffu) != 0u) fillBrickBits(words, x1, y1, z1, 2);
                continue;
            }
            if (!(n2.internal & (1u << c1))) continue;
            // A level-1 node's leaf mask is its 2^3 voxels' occupancy: each
            // nibble is one z slice's 2x2 voxels, spread into brick rows.
            const uint32_t voxels = v.childMasks(1, next1++).leaf;
            const int shift = x1 + 8 * y1;
            words[z1] |= spreadQuad(voxels & 15u) << shift;
            words[z1 + 1] |= spreadQuad(voxels >> 4) << shift;
        }
    }
}

/// Fills the cube table by one walk over the nodes above level 3.
struct TableFiller {
    const OctreeView& tree;
    const int32_t* origin;
    const int32_t* dims;
    std::vector<uint32_t>& value;
    std::vector<uint8_t>& kind;

    int64_t index(const int32_t c[3]) const { return (int64_t(c[2]) * dims[1] + c[1]) * dims[0] + c[0]; }

    /// The cubes of the cell [corner, corner + 2^log2Size)^3, clipped to the table.
    void fillCell(const int32_t corner[3], int log2Size, uint32_t colour)
    {
        int32_t lo[3], hi[3];
        cubesCovering(corner, log2Size, origin, dims, kOctreeBrickLevel, lo, hi);
        for (int32_t z = lo[2]; z <= hi[2]; ++z)
            for (int32_t y = lo[1]; y <= hi[1]; ++y)
                for (int32_t x = lo[0]; x <= hi[0]; ++x) {
                    const int32_t c[3] = {x, y, z};
                    value[size_t(index(c))] = colour;
                    kind[size_t(index(c))] = uint8_t(log2Size);
                }
    }

    /// A level-3 node: the cube's entry names it.
    void node(uint32_t nodeIndex, const int32_t corner[3])
    {
        int32_t c[3];
        for (int a = 0; a < 3; ++a) {
            c[a] = (corner[a] - origin[a]) >> kOctreeBrickLevel;
            if (c[a] < 0 || c[a] >= dims[a]) return; // a node holds voxels, so it lies in the bounds
        }
        value[size_t(index(c))] = nodeIndex;
        kind[size_t(index(c))] = OctreeCubeTableView::kCubeNode;
    }
};

/// The same marks for an octree, read from its nodes instead of asked cube by
/// cube: one visit per node at or above the cube level.  A node at the cube
/// level holds something; a uniform cell or (at a coarse level of detail) a
/// node rendered as one cell marks every cube it covers.
struct OctreeMarker {
    const OctreeView& tree;
    const int32_t* origin;
    const int32_t* dims;
    int log2Cell;
    std::vector<uint8_t>& occupancy;

    void markBlock(const int32_t corner[3], int log2Size)
    {
        int32_t lo[3], hi[3];
        cubesCovering(corner, log2Size, origin, dims, log2Cell, lo, hi);
        for (int32_t z = lo[2]; z <= hi[2]; ++z)
            for (int32_t y = lo[1]; y <= hi[1]; ++y)
                std::fill_n(occupancy.begin() + ((int64_t(z) * dims[1] + y) * dims[0] + lo[0]),
                            std::max(0, hi[0] - lo[0] + 1), uint8_t(1));
    }
};

} // namespace

OctreeCubeTable OctreeCubeTable::build(const OctreeView& view)
{
    const OctreeHeader& h = view.header;
    OctreeCubeTable t;
    if ((h.flags & (kOctreeEmpty | kOctreeRootIsLeaf)) || int(h.depth) <= kOctreeBrickLevel || view.bounds().empty())
        return t;
    const CoordBBox b = view.bounds();
    int64_t cubes = 1;
    for (int a = 0; a < 3; ++a) {
        // Cubes align to the tree's corner; one cube of margin on each side.
        const int32_t first = ((b.min[a] - h.origin[a]) >> kOctreeBrickLevel) - 1;
        const int32_t last = ((b.max[a] - h.origin[a]) >> kOctreeBrickLevel) + 1;
        t.mOrigin[a] = h.origin[a] + first * (1 << kOctreeBrickLevel);
        t.mDims[a] = last - first + 1;
        cubes *= t.mDims[a];
    }
    if (cubes > kMaxCubes) return OctreeCubeTable();
    // Margin cubes lie outside the root or the bounds: empty 8^3 cells (the
    // walk never asks there; the value only has to be harmless).
    t.mValue.assign(size_t(cubes), 0u);
    t.mKind.assign(size_t(cubes), uint8_t(kOctreeBrickLevel));
    TableFiller fill{view, t.mOrigin, t.mDims, t.mValue, t.mKind};
    walkOctreeDownTo(
        view, kOctreeBrickLevel, [&](int, uint32_t node, const int32_t corner[3]) { fill.node(node, corner); },
        [&](int log2Size, const int32_t corner[3], uint32_t colour, bool) { fill.fillCell(corner, log2Size, colour); });
    return t;
}

OctreeCubeTableView OctreeCubeTable::view() const
{
    OctreeCubeTableView v;
    if (mKind.empty()) return v;
    v.value = mValue.data();
    v.kind = mKind.data();
    for (int a = 0; a < 3; ++a) {
        v.origin[a] = mOrigin[a];
        v.dims[a] = mDims[a];
    }
    return v;
}

OctreeBricks OctreeBricks::build(const OctreeView& view)
{
    const OctreeHeader& h = view.header;
    OctreeBricks b;
    if ((h.flags & (kOctreeEmpty | kOctreeRootIsLeaf)) || int(h.depth) < kOctreeBrickLevel) return b;
    const uint32_t nodes = h.levels[kOctreeBrickLevel].nodeCount;
    if (nodes > kMaxNodes) return b;
    b.mMasks.assign(size_t(nodes) * kOctreeBrickWords, 0);
    uint64_t* masks = b.mMasks.data();
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, nodes, 512), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t n = r.begin(); n != r.end(); ++n) brickMask(view, n, masks + size_t(n) * kOctreeBrickWords);
    });
    return b;
}

OctreeBricksView OctreeBricks::view() const
{
    OctreeBricksView v;
    if (!mMasks.empty()) v.masks = mMasks.data();
    return v;
}

bool OctreeBrickRefinement::covers(const SkipGridView& grid, const OctreeView& view)
{
    const OctreeCubeTableView& t = view.cubes;
    return t.enabled() && view.bricks.enabled() && cubeTableOnSkipGrid(grid, t.origin, t.dims);
}

CubeRefinement::Answer OctreeBrickRefinement::refine(int64_t index, uint64_t words[8]) const
{
    const OctreeCubeTableView& t = mView.cubes;
    if (t.kind[index] == OctreeCubeTableView::kCubeNode) {
        // The cube is a level-3 node: its brick says where its voxels are.
        static_assert(kOctreeBrickWords == 8, "a brick is the cube's 8^3 bits");
        std::copy_n(mView.bricks.masks + uint64_t(t.value[index]) * kOctreeBrickWords, 8, words);
        return Answer::Voxels;
    }
    // A uniform cell of the tree: empty, or full (nothing finer to say).
    return (t.value[index] & 0xffu) == 0u ? Answer::Empty : Answer::WholeCube;
}

SkipGrid ViewAcceleration<OctreeView>::buildSkipGrid(const OctreeView& v, bool distances)
{
    return SkipGrid::build(v.bounds(), v.header.origin, 0, distances,
                           [&v](const CubeGridLayout& layout, std::vector<uint8_t>& occupancy) {
                               const OctreeHeader& h = v.header;
                               OctreeMarker marker{v, layout.origin, layout.dims, layout.log2Cell, occupancy};
                               if (h.flags & kOctreeRootIsLeaf) {
                                   if ((h.rootColour & 0xffu) != 0u) marker.markBlock(h.origin, int(h.depth));
                                   return;
                               }
                               // Stop at the cube level, or at the level of detail
                               // when that is coarser (its nodes render as cells).
                               walkOctreeDownTo(
                                   v, std::max(layout.log2Cell, int(v.lodLevel)),
                                   [&](int level, uint32_t node, const int32_t corner[3]) {
                                       if (level > v.lodLevel || (v.nodeColour(level, node) & 0xffu) != 0u)
                                           marker.markBlock(corner, level);
                                   },
                                   [&](int log2Size, const int32_t corner[3], uint32_t colour, bool) {
                                       if ((colour & 0xffu) != 0u) marker.markBlock(corner, log2Size);
                                   });
                           });
}

ViewAcceleration<OctreeView>::ContentData ViewAcceleration<OctreeView>::build(const OctreeView& view)
{
    ContentData data;
    if (view.lodLevel != 0) return data; // bricks and table describe full detail only
    data.bricks = OctreeBricks::build(view);
    data.cubes = OctreeCubeTable::build(view);
    return data;
}

void ViewAcceleration<OctreeView>::attach(OctreeView& view, const ContentData& data)
{
    view.bricks = data.bricks.view();
    view.cubes = data.cubes.view();
}

std::unique_ptr<CubeRefinement> ViewAcceleration<OctreeView>::refinement(const OctreeView& view,
                                                                         const SkipGridView& grid)
{
    if (!view.hasBrickGrid() || !OctreeBrickRefinement::covers(grid, view)) return nullptr;
    return std::make_unique<OctreeBrickRefinement>(view);
}

} // namespace vdbvox
