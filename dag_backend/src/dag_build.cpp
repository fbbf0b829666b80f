// dag_build.cpp — octree to DAG (shared subtrees, ranked colours) and the
// cell walk back (host).
#include "dag_build.h"

#include "dag_colours.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/math.h"
#include "vdbvox/base/morton.h"
#include "vdbvox/base/radix_sort.h"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

namespace vdbvox::dag {

namespace {

uint64_t mix(uint64_t h, uint64_t v)
{
    // splitmix64's finaliser over a running combination: cheap and well spread.
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebull;
    h ^= h >> 31;
    return h;
}

/// Identical items found: `hash[i]` for each of n items, `same(i, j)` their
/// full comparison.  Gives every item the id of its class, ids numbered in
/// the order classes first appear, and the first item of every class.
template <class Same>
void shareIdentical(size_t n, const std::vector<uint64_t>& hash, Same same, std::vector<uint32_t>& id,
                    std::vector<uint32_t>& firsts)
{
    struct Item {
        uint64_t hash;
        uint32_t index;
    };
    std::vector<Item> order(n);
    tbb::parallel_for(size_t(0), n, [&](size_t i) { order[i] = {hash[i], uint32_t(i)}; });
    // Stable: equal hashes keep ascending indices, so a class's first
    // member in a run is its first appearance.
    stableRadixSort(order, [](const Item& it) { return it.hash; });
    std::vector<uint32_t> first(n);
    std::vector<uint32_t> classes;
    for (size_t s = 0; s < n;) {
        size_t e = s + 1;
        while (e < n && order[e].hash == order[s].hash) ++e;
        classes.clear();
        for (size_t k = s; k < e; ++k) {
            const uint32_t i = order[k].index;
            uint32_t rep = i;
            for (const uint32_t c : classes)
                if (same(c, i)) {
                    rep = c;
                    break;
                }
            if (rep == i) classes.push_back(i);
            first[i] = rep;
        }
        s = e;
    }
    id.resize(n);
    firsts.clear();
    for (size_t i = 0; i < n; ++i) {
        if (first[i] == i) {
            id[i] = uint32_t(firsts.size());
            firsts.push_back(uint32_t(i));
        } else {
            id[i] = id[first[i]];
        }
    }
}

/// The buffer: header, pools root first, palette, blocks, stream.
Buffer assemble(DagHeader h, const std::vector<std::vector<uint32_t>>& pools, const EncodedColours& colours)
{
    const int depth = int(h.depth);
    uint64_t offset = alignUp(sizeof(DagHeader), 8);
    for (int L = depth; L >= kDagMinDepth; --L) {
        if (pools[size_t(L)].empty()) continue;
        VDBVOX_CHECK(pools[size_t(L)].size() <= UINT32_MAX, "DAG level ", L, " exceeds 2^32 words");
        h.levels[L].nodesOffset = offset;
        h.levels[L].nodeWords = uint32_t(pools[size_t(L)].size());
        offset += alignUp(pools[size_t(L)].size() * 4, 8);
    }
    h.colours.paletteOffset = offset;
    h.colours.paletteCount = uint32_t(colours.palette.size());
    h.colours.paletteBits = colours.paletteBits;
    offset += alignUp(colours.palette.size() * 4, 8);
    h.colours.blocksOffset = offset;
    h.colours.blockCount = colours.blocks.size();
    offset += colours.blocks.size() * 8;
    h.colours.streamOffset = offset;
    h.colours.streamWords = colours.stream.size();
    offset += alignUp(colours.stream.size() * 4, 8);
    h.bufferBytes = offset;

    Buffer buffer(size_t(offset / 8));
    auto* bytes = reinterpret_cast<uint8_t*>(buffer.data());
    std::memset(bytes, 0, size_t(offset));
    std::memcpy(bytes, &h, sizeof h);
    for (int L = depth; L >= kDagMinDepth; --L)
        if (!pools[size_t(L)].empty())
            std::memcpy(bytes + h.levels[L].nodesOffset, pools[size_t(L)].data(), pools[size_t(L)].size() * 4);
    if (!colours.palette.empty())
        std::memcpy(bytes + h.colours.paletteOffset, colours.palette.data(), colours.palette.size() * 4);
    if (!colours.blocks.empty())
        std::memcpy(bytes + h.colours.blocksOffset, colours.blocks.data(), colours.blocks.size() * 8);
    if (!colours.stream.empty())
        std::memcpy(bytes + h.colours.streamOffset, colours.stream.data(), colours.stream.size() * 4);
    return buffer;
}

DagHeader headerFrom(const OctreeHeader& oh)
{
    DagHeader h{};
    h.depth = oh.depth;
    for (int a = 0; a < 3; ++a) {
        h.origin[a] = oh.origin[a];
        h.boundsMin[a] = oh.boundsMin[a];
        h.boundsMax[a] = oh.boundsMax[a];
    }
    h.activeVoxels = oh.activeVoxels;
    return h;
}

} // namespace

Buffer emptyBuffer(int depth, const Coord& origin)
{
    DagHeader h{};
    h.depth = uint32_t(depth);
    h.flags = kDagEmpty;
    h.origin[0] = origin.x;
    h.origin[1] = origin.y;
    h.origin[2] = origin.z;
    return assemble(h, std::vector<std::vector<uint32_t>>(size_t(depth) + 1), EncodedColours{});
}

Buffer buildFromOctree(const OctreeView& tree)
{
    const OctreeHeader& oh = tree.header;
    const int depth = int(oh.depth);
    VDBVOX_CHECK(depth >= kDagMinDepth && depth <= kDagMaxDepth, "DAG depth ", depth, " is outside ", kDagMinDepth,
                 "..", kDagMaxDepth);
    if (oh.flags & kOctreeEmpty) return emptyBuffer(depth, Coord(oh.origin[0], oh.origin[1], oh.origin[2]));
    DagHeader h = headerFrom(oh);
    std::vector<std::vector<uint32_t>> pools(size_t(depth) + 1);
    if (oh.flags & kOctreeRootIsLeaf) {
        h.flags = kDagRootIsLeaf;
        h.rootColour = oh.rootColour;
        h.cellCount = 1;
        const uint32_t colour = oh.rootColour;
        return assemble(h, pools, encodeColours(&colour, 1));
    }

    // Bottom-up: the cells below every octree node (per level, node order),
    // and at levels >= 2 the id of its shared DAG node and the word offset
    // of every id in its level's pool.
    std::vector<std::vector<uint64_t>> cells(size_t(depth) + 1);
    std::vector<std::vector<uint32_t>> ids(size_t(depth) + 1);
    std::vector<std::vector<uint32_t>> offsets(size_t(depth) + 1);
    {
        const uint32_t n1 = oh.levels[1].nodeCount;
        cells[1].resize(n1);
        std::vector<uint8_t> seen(256, 0);
        for (uint32_t i = 0; i < n1; ++i) {
            const uint32_t mask = tree.childMasks(1, i).leaf;
            cells[1][i] = uint64_t(popcount64(mask));
            seen[mask] = 1;
        }
        h.levels[1].instances = n1;
        h.levels[1].nodeCount = uint32_t(std::count(seen.begin(), seen.end(), uint8_t(1)));
    }
    for (int L = 2; L <= depth; ++L) {
        const uint32_t n = oh.levels[L].nodeCount;
        std::vector<uint64_t> hash(n);
        cells[size_t(L)].resize(n);
        // A level-2 node's key is its masks and its children's voxel masks;
        // above, its masks and its children's ids.
        std::vector<uint64_t> voxelMasks(L == 2 ? n : 0);
        tbb::parallel_for(uint32_t(0), n, [&](uint32_t i) {
            const OctreeView::ChildMasks m = tree.childMasks(L, i);
            uint64_t count = uint64_t(popcount64(m.leaf));
            uint64_t hv = mix(0, m.internal | (m.leaf << 8));
            uint32_t next = m.firstNode;
            uint64_t vm = 0;
            for (int c = 0; c < 8; ++c) {
                if (!(m.internal & (1u << c))) continue;
                const uint32_t child = next++;
                count += cells[size_t(L - 1)][child];
                if (L == 2) vm |= uint64_t(tree.childMasks(1, child).leaf) << (8 * c);
                else hv = mix(hv, ids[size_t(L - 1)][child]);
            }
            if (L == 2) {
                voxelMasks[i] = vm;
                hv = mix(hv, vm);
            }
            cells[size_t(L)][i] = count;
            hash[i] = hv;
        });
        auto same = [&](uint32_t a, uint32_t b) {
            const OctreeView::ChildMasks ma = tree.childMasks(L, a), mb = tree.childMasks(L, b);
            if (ma.internal != mb.internal || ma.leaf != mb.leaf) return false;
            if (L == 2) return voxelMasks[a] == voxelMasks[b];
            const int k = popcount64(ma.internal);
            for (int j = 0; j < k; ++j)
                if (ids[size_t(L - 1)][ma.firstNode + uint32_t(j)] != ids[size_t(L - 1)][mb.firstNode + uint32_t(j)])
                    return false;
            return true;
        };
        std::vector<uint32_t> firsts;
        shareIdentical(n, hash, same, ids[size_t(L)], firsts);
        hash = {};
        // The pool: the distinct nodes in id order.
        const uint32_t distinct = uint32_t(firsts.size());
        std::vector<uint32_t>& offs = offsets[size_t(L)];
        offs.resize(distinct);
        uint64_t words = 0;
        for (uint32_t d = 0; d < distinct; ++d) {
            offs[d] = uint32_t(words);
            words += L == 2 ? kDagLevel2Words
                            : dagFixedWords(L) + uint32_t(popcount64(tree.childMasks(L, firsts[d]).internal));
            VDBVOX_CHECK(words <= UINT32_MAX, "DAG level ", L, " exceeds 2^32 words");
        }
        std::vector<uint32_t>& pool = pools[size_t(L)];
        pool.resize(size_t(words));
        tbb::parallel_for(uint32_t(0), distinct, [&](uint32_t d) {
            const uint32_t i = firsts[d];
            const OctreeView::ChildMasks m = tree.childMasks(L, i);
            uint32_t* out = pool.data() + offs[d];
            out[0] = m.internal | (m.leaf << 8);
            if (L == 2) {
                out[1] = uint32_t(voxelMasks[i]);
                out[2] = uint32_t(voxelMasks[i] >> 32);
                return;
            }
            const uint64_t count = cells[size_t(L)][i];
            if (L <= kDagShortCountMaxLevel) {
                out[0] |= uint32_t(count) << 16; // at most 8^5 cells
            } else {
                out[1] = uint32_t(count);
                out[2] = uint32_t(count >> 32);
            }
            const uint32_t first = dagFixedWords(L);
            const int k = popcount64(m.internal);
            for (int j = 0; j < k; ++j)
                out[first + uint32_t(j)] = offsets[size_t(L - 1)][ids[size_t(L - 1)][m.firstNode + uint32_t(j)]];
        });
        h.levels[L].nodeCount = distinct;
        h.levels[L].instances = n;
        ids[size_t(L - 1)] = {};
        offsets[size_t(L - 1)] = {};
    }
    h.cellCount = cells[size_t(depth)][0];

    // Top-down: every node's first rank, and each leaf child's colour
    // written at its rank, a level at a time in parallel.
    UninitializedVector<uint32_t> colours(size_t(h.cellCount));
    std::vector<uint64_t> rank{0}, below;
    for (int L = depth; L >= 1; --L) {
        const uint32_t n = oh.levels[L].nodeCount;
        if (L > 1) below.assign(oh.levels[L - 1].nodeCount, 0);
        tbb::parallel_for(uint32_t(0), n, [&](uint32_t i) {
            const OctreeView::ChildMasks m = tree.childMasks(L, i);
            uint64_t r = rank[i];
            uint32_t nextNode = m.firstNode, nextLeaf = m.firstLeaf;
            for (int c = 0; c < 8; ++c) {
                if (m.internal & (1u << c)) {
                    below[nextNode] = r;
                    r += cells[size_t(L - 1)][nextNode++];
                } else if (m.leaf & (1u << c)) {
                    colours[size_t(r++)] = tree.leafColour(L, nextLeaf++);
                }
            }
        });
        cells[size_t(L)] = {};
        rank.swap(below);
    }
    return assemble(h, pools, encodeColours(colours.data(), h.cellCount));
}

void forEachCell(const DagView& view, const std::function<void(uint64_t key, int level, uint32_t colour)>& fn)
{
    const DagHeader& h = view.header;
    if (h.flags & kDagEmpty) return;
    if (h.flags & kDagRootIsLeaf) {
        fn(0, int(h.depth), h.rootColour);
        return;
    }
    uint64_t rank = 0;
    // Depth-first in slot order: cells come in rank order.
    auto walk = [&](auto&& self, int level, uint32_t offset, uint64_t key) -> void {
        const uint32_t* n = view.node(level, offset);
        const uint32_t internal = DagView::internalMask(n), leaf = DagView::leafMask(n);
        const int b = level - 1;
        const uint32_t* child = n + (level == 2 ? 0u : dagFixedWords(level));
        for (int c = 0; c < 8; ++c) {
            const uint64_t childKey = key | (uint64_t(c) << (3 * b));
            if (leaf & (1u << c)) {
                fn(childKey, b, view.colourOf(rank++));
            } else if (internal & (1u << c)) {
                if (level == 2) {
                    const uint32_t mask = uint32_t(DagView::voxelMasks(n) >> (8 * c)) & 0xffu;
                    for (int v = 0; v < 8; ++v)
                        if (mask & (1u << v)) fn(childKey | uint64_t(v), 0, view.colourOf(rank++));
                } else {
                    self(self, level - 1, *child++, childKey);
                }
            }
        }
    };
    walk(walk, int(h.depth), 0u, 0u);
}

} // namespace vdbvox::dag
