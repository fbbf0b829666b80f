// octree_bricks.cpp — flattening level-3 nodes into occupancy bricks (host).
#include "vdbvox/octree_bricks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace vdbvox {

namespace {

/// Sets the bits of the cube [x0, x0 + n)^3 (brick coordinates).
void fillBits(uint64_t* words, int x0, int y0, int z0, int n)
{
    const uint64_t row = ((uint64_t(1) << n) - 1) << x0;
    uint64_t slice = 0;
    for (int y = y0; y < y0 + n; ++y) slice |= row << (8 * y);
    for (int z = z0; z < z0 + n; ++z) words[z] |= slice;
}

/// The 512-bit occupancy of level-3 node `node`.  A level-1 node's leaf mask
/// is its 2^3 voxels' occupancy as it stands (its children are voxels).
void brickMask(const OctreeView& v, uint32_t node, uint64_t* words)
{
    for (int c2 = 0; c2 < 8; ++c2) {
        const int x2 = (c2 & 1) * 4, y2 = ((c2 >> 1) & 1) * 4, z2 = (c2 >> 2) * 4;
        const OctreeView::ChildRef n2 = v.child(3, node, c2);
        if (n2.kind == OctreeView::Child::Empty) continue;
        if (n2.kind == OctreeView::Child::Leaf) {
            if ((v.leafColour(3, n2.index) & 0xffu) != 0u) fillBits(words, x2, y2, z2, 4);
            continue;
        }
        for (int c1 = 0; c1 < 8; ++c1) {
            const int x1 = x2 + (c1 & 1) * 2, y1 = y2 + ((c1 >> 1) & 1) * 2, z1 = z2 + (c1 >> 2) * 2;
            const OctreeView::ChildRef n1 = v.child(2, n2.index, c1);
            if (n1.kind == OctreeView::Child::Empty) continue;
            if (n1.kind == OctreeView::Child::Leaf) {
                if ((v.leafColour(2, n1.index) & 0xffu) != 0u) fillBits(words, x1, y1, z1, 2);
                continue;
            }
            const OctreeGroup& g = v.group(1, n1.index);
            const uint32_t voxels = uint32_t(g.leafMasks >> (8 * (n1.index & 7u))) & 0xffu;
            for (int c0 = 0; c0 < 8; ++c0)
                if (voxels & (1u << c0))
                    words[z1 + (c0 >> 2)] |= uint64_t(1) << ((x1 + (c0 & 1)) + 8 * (y1 + ((c0 >> 1) & 1)));
        }
    }
}

} // namespace

std::vector<uint64_t> buildOctreeBricks(const OctreeView& view)
{
    const OctreeHeader& h = view.header;
    if ((h.flags & (kOctreeEmpty | kOctreeRootIsLeaf)) || int(h.depth) < kOctreeBrickLevel) return {};
    const uint32_t nodes = h.levels[kOctreeBrickLevel].nodeCount;
    std::vector<uint64_t> masks(size_t(nodes) * kOctreeBrickWords, 0);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, nodes, 512), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t n = r.begin(); n != r.end(); ++n) brickMask(view, n, masks.data() + size_t(n) * kOctreeBrickWords);
    });
    return masks;
}

} // namespace vdbvox
