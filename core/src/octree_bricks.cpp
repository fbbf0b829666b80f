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

/// The 2x2 voxels of nibble n (bit c: x = c & 1, y = c >> 1) as bits of one
/// brick word (x + 8y).
inline uint64_t spreadQuad(uint32_t n)
{
    return uint64_t(n & 1u) | (uint64_t((n >> 1) & 1u) << 1) | (uint64_t((n >> 2) & 1u) << 8) |
           (uint64_t((n >> 3) & 1u) << 9);
}

/// Corner (0 or half) of child slot c along each axis.
inline int slotX(int c, int half) { return (c & 1) * half; }
inline int slotY(int c, int half) { return ((c >> 1) & 1) * half; }
inline int slotZ(int c, int half) { return (c >> 2) * half; }

/// The 512-bit occupancy of level-3 node `node`, visiting only its children.
void brickMask(const OctreeView& v, uint32_t node, uint64_t* words)
{
    const OctreeView::ChildMasks n3 = v.childMasks(3, node);
    uint32_t leaf3 = n3.firstLeaf, next2 = n3.firstNode;
    for (int c2 = 0; c2 < 8; ++c2) {
        const int x2 = slotX(c2, 4), y2 = slotY(c2, 4), z2 = slotZ(c2, 4);
        if (n3.leaf & (1u << c2)) {
            if ((v.leafColour(3, leaf3++) & 0xffu) != 0u) fillBits(words, x2, y2, z2, 4);
            continue;
        }
        if (!(n3.internal & (1u << c2))) continue;
        const OctreeView::ChildMasks n2 = v.childMasks(2, next2++);
        uint32_t leaf2 = n2.firstLeaf, next1 = n2.firstNode;
        for (int c1 = 0; c1 < 8; ++c1) {
            const int x1 = x2 + slotX(c1, 2), y1 = y2 + slotY(c1, 2), z1 = z2 + slotZ(c1, 2);
            if (n2.leaf & (1u << c1)) {
                if ((v.leafColour(2, leaf2++) & 0xffu) != 0u) fillBits(words, x1, y1, z1, 2);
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
