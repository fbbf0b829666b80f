// render/accel/dag_acceleration.cpp — the DAG's brick grid, skip-grid
// occupancy and start-depth refinement (host).
#include "vdbvox/render/accel/dag_acceleration.h"

#include "brick_util.h"

#include "vdbvox/render/accel/walker_occupancy.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

namespace {

/// The 512-bit occupancy of the level-3 node at bit `address`.
void brickMask(const DagView& v, uint32_t address, uint64_t* words)
{
    const DagView::Node n3 = v.decode(kDagBrickLevel, address);
    DagView::RefCursor at = DagView::refsOf(n3);
    uint32_t index = 0;
    for (int c2 = 0; c2 < 8; ++c2) {
        const int x2 = (c2 & 1) * 4, y2 = ((c2 >> 1) & 1) * 4, z2 = (c2 >> 2) * 4;
        if (n3.leaf & (1u << c2)) {
            fillBrickBits(words, x2, y2, z2, 4);
            continue;
        }
        if (!(n3.internal & (1u << c2))) continue;
        index = v.readChild(kDagBrickLevel, at, index);
        const uint64_t voxelMasks = v.level2Masks(index);
        const uint32_t leaf = v.level2Leaf(index);
        for (int c1 = 0; c1 < 8; ++c1) {
            const int x1 = x2 + (c1 & 1) * 2, y1 = y2 + ((c1 >> 1) & 1) * 2, z1 = z2 + (c1 >> 2) * 2;
            if (leaf & (1u << c1)) {
                fillBrickBits(words, x1, y1, z1, 2);
                continue;
            }
            const uint32_t m = uint32_t(voxelMasks >> (8 * c1)) & 0xffu;
            for (int vi = 0; vi < 8; ++vi)
                if (m & (1u << vi))
                    words[z1 + (vi >> 2)] |= uint64_t(1) << ((x1 + (vi & 1)) + 8 * (y1 + ((vi >> 1) & 1)));
        }
    }
}

} // namespace

DagBrickGrid DagBrickGrid::build(const DagView& view)
{
    const DagHeader& h = view.header;
    DagBrickGrid g;
    if ((h.flags & (kDagEmpty | kDagRootIsLeaf)) || int(h.depth) <= kDagBrickLevel || view.bounds().empty()) return g;
    const CoordBBox b = view.bounds();
    int64_t cubes = 1;
    for (int a = 0; a < 3; ++a) {
        // Cubes align to the DAG's corner; one cube of margin on each side
        // (the octree's table and the skip grid use the same cubes).
        const int32_t first = ((b.min[a] - h.origin[a]) >> kDagBrickLevel) - 1;
        const int32_t last = ((b.max[a] - h.origin[a]) >> kDagBrickLevel) + 1;
        g.mOrigin[a] = h.origin[a] + first * (1 << kDagBrickLevel);
        g.mDims[a] = last - first + 1;
        cubes *= g.mDims[a];
    }
    if (cubes > kMaxCubes) return DagBrickGrid();

    // One brick per distinct level-3 node, in pool order.
    const DagLevel& l3 = h.levels[kDagBrickLevel];
    std::vector<uint32_t> starts;
    starts.reserve(l3.nodeCount);
    for (uint64_t at = 0; at < l3.poolBits; at += view.nodeBits(kDagBrickLevel, uint32_t(at)))
        starts.push_back(uint32_t(at));
    auto brickOf = [&starts](uint32_t address) {
        return uint32_t(std::lower_bound(starts.begin(), starts.end(), address) - starts.begin());
    };
    g.mMasks.assign(starts.size() * 8, 0u);
    tbb::parallel_for(size_t(0), starts.size(), [&](size_t k) { brickMask(view, starts[k], g.mMasks.data() + 8 * k); });

    // The table: one walk down to level 3, ranking as it goes.  Margin
    // cubes stay empty 8^3 cells (the walk never asks there).
    g.mValue.assign(size_t(cubes), 0u);
    g.mKind.assign(size_t(cubes), uint8_t(kDagBrickLevel));
    auto index = [&](const int32_t c[3]) { return (int64_t(c[2]) * g.mDims[1] + c[1]) * g.mDims[0] + c[0]; };
    auto fillCell = [&](const int32_t corner[3], int log2Size, uint32_t colour) {
        int32_t lo[3], hi[3];
        cubesCovering(corner, log2Size, g.mOrigin, g.mDims, kDagBrickLevel, lo, hi);
        for (int32_t z = lo[2]; z <= hi[2]; ++z)
            for (int32_t y = lo[1]; y <= hi[1]; ++y)
                for (int32_t x = lo[0]; x <= hi[0]; ++x) {
                    const int32_t c[3] = {x, y, z};
                    g.mValue[size_t(index(c))] = colour;
                    g.mKind[size_t(index(c))] = uint8_t(log2Size);
                }
    };
    const bool ranked = view.ranked();
    auto walk = [&](auto&& self, int level, uint32_t address, const int32_t corner[3], uint64_t rank) -> void {
        const DagView::Node n = view.decode(level, address);
        const int32_t half = int32_t(1) << (level - 1);
        DagView::RefCursor at = DagView::refsOf(n);
        uint32_t child = 0;
        for (int c = 0; c < 8; ++c) {
            const int32_t in[3] = {corner[0] + (c & 1) * half, corner[1] + ((c >> 1) & 1) * half,
                                   corner[2] + (c >> 2) * half};
            if (n.leaf & (1u << c)) {
                fillCell(in, level - 1, view.colourOf(rank++));
            } else if (n.internal & (1u << c)) {
                child = view.readChild(level, at, child);
                if (level - 1 == kDagBrickLevel) {
                    int32_t cube[3];
                    bool inside = true;
                    for (int a = 0; a < 3; ++a) {
                        cube[a] = (in[a] - g.mOrigin[a]) >> kDagBrickLevel;
                        inside = inside && cube[a] >= 0 && cube[a] < g.mDims[a];
                    }
                    if (inside) { // a node holds voxels, so it lies in the bounds
                        g.mValue[size_t(index(cube))] = uint32_t(g.mInstances.size());
                        g.mKind[size_t(index(cube))] = kBrickCube;
                        g.mInstances.push_back({child, brickOf(child), rank});
                    }
                } else {
                    self(self, level - 1, child, in, rank);
                }
                if (ranked) rank += view.decode(level - 1, child).cells;
            } else {
                fillCell(in, level - 1, 0u);
            }
        }
    };
    walk(walk, int(h.depth), 0u, h.origin, 0u);
    return g;
}

DagTopTable DagTopTable::build(const DagView& view)
{
    const DagHeader& h = view.header;
    const int depth = int(h.depth);
    DagTopTable t;
    if ((h.flags & (kDagEmpty | kDagRootIsLeaf)) || depth < 4) return t;
    // Whole levels from the root down to level 4 at most: a level-3 node's
    // children are level-2 records, named by index ("next" is index + 1), so
    // it decodes cheaply, and its level is the biggest (measured: decoding
    // it per frame cost more than it saved).
    int lowest = depth + 1;
    uint64_t total = 0;
    for (int L = depth; L >= 4; --L) {
        if (total + h.levels[L].nodeCount > kMaxNodes) break;
        total += h.levels[L].nodeCount;
        lowest = L;
    }
    if (lowest > depth) return t;
    std::vector<std::vector<uint32_t>> starts(size_t(depth) + 1);
    uint32_t next = 0;
    for (int L = depth; L >= lowest; --L) {
        t.mView.first[L] = next;
        next += h.levels[L].nodeCount;
        std::vector<uint32_t>& s = starts[size_t(L)];
        s.reserve(h.levels[L].nodeCount);
        for (uint64_t at = 0; at < h.levels[L].poolBits; at += view.nodeBits(L, uint32_t(at)))
            s.push_back(uint32_t(at));
    }
    t.mNodes.resize(total);
    for (int L = depth; L >= lowest; --L) {
        const std::vector<uint32_t>& s = starts[size_t(L)];
        tbb::parallel_for(size_t(0), s.size(), [&](size_t i) {
            const DagView::Node n = view.decode(L, s[i]);
            DagTopNode& out = t.mNodes[t.mView.first[L] + i];
            out.internal = n.internal;
            out.leaf = n.leaf;
            out.cells = n.cells;
            uint32_t children[8] = {};
            view.childAddresses(L, n, children);
            for (int c = 0; c < 8; ++c) {
                if (!(n.internal & (1u << c))) {
                    out.child[c] = 0;
                } else if (L - 1 >= lowest) {
                    const std::vector<uint32_t>& below = starts[size_t(L - 1)];
                    out.child[c] = t.mView.first[L - 1] +
                                   uint32_t(std::lower_bound(below.begin(), below.end(), children[c]) - below.begin());
                } else {
                    out.child[c] = children[c];
                }
            }
        });
    }
    t.mView.lowest = lowest;
    t.mView.nodes = t.mNodes.data();
    return t;
}

DagTopView DagTopTable::view() const
{
    DagTopView v = mView;
    v.nodes = mNodes.empty() ? nullptr : mNodes.data();
    return v;
}

DagBrickGridView DagBrickGrid::view() const
{
    DagBrickGridView v;
    if (mKind.empty()) return v;
    v.value = mValue.data();
    v.kind = mKind.data();
    v.brickMasks = mMasks.data();
    v.instances = mInstances.data();
    for (int a = 0; a < 3; ++a) {
        v.origin[a] = mOrigin[a];
        v.dims[a] = mDims[a];
    }
    return v;
}

bool DagBrickRefinement::covers(const SkipGridView& grid, const DagView& view)
{
    static_assert(kDagBrickLevel == 3, "the cube table's cubes are 8^3");
    const DagBrickGridView& t = view.grid;
    return t.enabled() && cubeTableOnSkipGrid(grid, t.origin, t.dims);
}

CubeRefinement::Answer DagBrickRefinement::refine(int64_t index, uint64_t words[8]) const
{
    const DagBrickGridView& t = mView.grid;
    if (t.kind[index] == kBrickCube) {
        std::copy_n(t.brickMasks + uint64_t(t.instances[t.value[index]].brick) * 8u, 8, words);
        return Answer::Voxels;
    }
    return (t.value[index] & 0xffu) == 0u ? Answer::Empty : Answer::WholeCube;
}

SkipGrid ViewAcceleration<DagView>::buildSkipGrid(const DagView& view, bool distances)
{
    if (view.header.flags & kDagEmpty) return SkipGrid();
    // The occupancy walks cross the upper levels as a frame's rays do: the
    // view's decoded top levels where it has them attached, else its own.
    DagTopTable own;
    DagView walked = view;
    if (!view.top.nodes) {
        own = DagTopTable::build(view);
        walked.top = own.view();
    }
    return SkipGrid::build(walked.bounds(), walked.header.origin, 0, distances,
                           [&walked](const CubeGridLayout& layout, std::vector<uint8_t>& occupancy) {
                               markOccupiedByWalker<DagView::Walker>(walked.bounds(), layout, occupancy,
                                                                     [&walked] { return DagView::Walker(walked); });
                           });
}

ViewAcceleration<DagView>::ContentData ViewAcceleration<DagView>::build(const DagView& view)
{
    ContentData data;
    data.top = DagTopTable::build(view);
    if (view.lodLevel != 0) return data; // the grid describes full detail only
    DagView decoded = view;
    decoded.top = data.top.view();
    data.grid = DagBrickGrid::build(decoded);
    return data;
}

void ViewAcceleration<DagView>::attach(DagView& view, const ContentData& data)
{
    view.top = data.top.view();
    view.grid = data.grid.view();
}

std::unique_ptr<CubeRefinement> ViewAcceleration<DagView>::refinement(const DagView& view, const SkipGridView& grid)
{
    if (!view.hasBrickGrid() || !DagBrickRefinement::covers(grid, view)) return nullptr;
    return std::make_unique<DagBrickRefinement>(view);
}

} // namespace vdbvox
