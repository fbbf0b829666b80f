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

/// One level's pool as it goes into the buffer (level 2: its records'
/// bytes; above: the bit stream's words with the padding word).
using Pool = std::vector<uint32_t>;

/// The buffer: header, pools root first, palette, blocks, stream.  The
/// levels' poolBits and node counts are already in `h`.
Buffer assemble(DagHeader h, const std::vector<Pool>& pools, const EncodedColours& colours)
{
    const int depth = int(h.depth);
    uint64_t offset = alignUp(sizeof(DagHeader), 8);
    for (int L = depth; L >= kDagMinDepth; --L) {
        if (pools[size_t(L)].empty()) continue;
        h.levels[L].nodesOffset = offset;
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

/// Bits needed for v (0 for 0).
uint32_t widthOf(uint64_t v)
{
    uint32_t w = 0;
    for (; v; v >>= 1) ++w;
    return w;
}

/// The reference classes that code `hist` (hist[w]: values needing w bits)
/// in the fewest bits: 1, 2 or 4 ascending widths, the last the widest
/// value's.  Deterministic (the first minimum in a fixed order; fewer
/// classes win ties).
void chooseClasses(const std::vector<uint64_t>& hist, DagLevel& level)
{
    int widest = 0;
    for (int w = 0; w < int(hist.size()); ++w)
        if (hist[size_t(w)]) widest = w;
    std::vector<uint64_t> upTo(size_t(widest) + 2, 0); // upTo[w + 1]: values needing <= w bits
    for (int w = 0; w <= widest; ++w) upTo[size_t(w) + 1] = upTo[size_t(w)] + hist[size_t(w)];
    auto cost = [&](const int* widths, int n, int tagBits) {
        uint64_t bits = 0;
        int prev = -1;
        for (int k = 0; k < n; ++k) {
            bits += (upTo[size_t(widths[k]) + 1] - upTo[size_t(prev) + 1]) * uint64_t(widths[k] + tagBits);
            prev = widths[k];
        }
        return bits;
    };
    int best[4] = {widest, 0, 0, 0};
    int bestTag = 0;
    uint64_t bestBits = cost(best, 1, 0);
    for (int a = 0; a < widest; ++a) {
        const int w2[2] = {a, widest};
        const uint64_t b2 = cost(w2, 2, 1);
        if (b2 < bestBits) {
            bestBits = b2;
            bestTag = 1;
            best[0] = a, best[1] = widest, best[2] = best[3] = 0;
        }
    }
    for (int a = 0; a < widest; ++a)
        for (int b = a + 1; b < widest; ++b)
            for (int c = b + 1; c < widest; ++c) {
                const int w4[4] = {a, b, c, widest};
                const uint64_t b4 = cost(w4, 4, 2);
                if (b4 < bestBits) {
                    bestBits = b4;
                    bestTag = 2;
                    std::copy(w4, w4 + 4, best);
                }
            }
    level.tagBits = uint8_t(bestTag);
    for (int k = 0; k < kDagMaxRefClasses; ++k) level.refWidths[k] = uint8_t(k < (1 << bestTag) ? best[k] : 0);
}

/// Appends bits LSB first to a uint32 stream.
struct BitWriter {
    Pool& words;
    uint64_t bit = 0;
    void put(uint64_t value, uint32_t width)
    {
        for (uint32_t done = 0; done < width;) {
            const uint32_t at = uint32_t(bit & 31u), take = std::min(width - done, 32u - at);
            if (at == 0) words.push_back(0u);
            words.back() |= uint32_t(((value >> done) & ((uint64_t(1) << take) - 1u)) << at);
            done += take;
            bit += take;
        }
    }
};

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
    return assemble(h, std::vector<Pool>(size_t(depth) + 1), EncodedColours{});
}

Buffer buildFromOctree(const OctreeView& tree)
{
    const OctreeHeader& oh = tree.header;
    const int depth = int(oh.depth);
    VDBVOX_CHECK(depth >= kDagMinDepth && depth <= kDagMaxDepth, "DAG depth ", depth, " is outside ", kDagMinDepth,
                 "..", kDagMaxDepth);
    if (oh.flags & kOctreeEmpty) return emptyBuffer(depth, Coord(oh.origin[0], oh.origin[1], oh.origin[2]));
    DagHeader h = headerFrom(oh);
    std::vector<Pool> pools(size_t(depth) + 1);
    if (oh.flags & kOctreeRootIsLeaf) {
        h.flags = kDagRootIsLeaf;
        h.rootColour = oh.rootColour;
        h.cellCount = 1;
        const uint32_t colour = oh.rootColour;
        return assemble(h, pools, encodeColours(&colour, 1));
    }

    // Ranks matter only with more than one colour: then nodes store counts.
    bool ranked = false;
    {
        uint32_t first = 0;
        bool have = false;
        for (int L = 1; L <= depth && !ranked; ++L)
            for (uint32_t i = 0; i < oh.levels[L].leafCount; ++i) {
                const uint32_t c = tree.leafColour(L, i);
                if (have && c != first) {
                    ranked = true;
                    break;
                }
                first = c;
                have = true;
            }
    }

    // Bottom-up: the cells below every octree node (per level, node order),
    // at levels >= 2 the id of its shared DAG node (ids in order of first
    // appearance), and once a level is coded the position of every id in
    // its pool and its address (level 2: record index; above: bit offset).
    std::vector<std::vector<uint64_t>> cells(size_t(depth) + 1);
    std::vector<std::vector<uint32_t>> ids(size_t(depth) + 1);
    std::vector<std::vector<uint32_t>> firstsOf(size_t(depth) + 1);
    std::vector<uint32_t> position, address; // of level L - 1's ids, once coded
    std::vector<uint64_t> level2Masks;       // by id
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
    // Level 2's records in the order given: `order[p]` is the id at position p.
    auto codeLevel2 = [&](const std::vector<uint32_t>& order) {
        const uint32_t n = uint32_t(order.size());
        Pool& pool = pools[2];
        pool.assign(size_t(dagLevel2Bytes(n) / 4), 0u);
        auto* masks = reinterpret_cast<uint64_t*>(pool.data());
        auto* leaves = reinterpret_cast<uint8_t*>(pool.data()) + 8 * uint64_t(n);
        position.assign(n, 0);
        for (uint32_t p = 0; p < n; ++p) {
            const uint32_t id = order[p];
            masks[p] = level2Masks[id];
            leaves[p] = uint8_t(tree.childMasks(2, firstsOf[2][id]).leaf);
            position[id] = p;
        }
        address = position;
        h.levels[2].nodeCount = n;
        level2Masks = {};
    };
    // Level L >= 3's distinct nodes in id order, into its bit stream.
    auto codeLevel = [&](int L) {
        const std::vector<uint32_t>& firsts = firstsOf[size_t(L)];
        const uint32_t distinct = uint32_t(firsts.size());
        const std::vector<uint32_t>& childIds = ids[size_t(L - 1)];
        DagLevel& level = h.levels[L];
        // What each reference's value is: 0 for "the node after the
        // previous child's", else the address + 1.
        auto valueOf = [&](const OctreeView::ChildMasks& m, int j) -> uint64_t {
            const uint32_t id = childIds[m.firstNode + uint32_t(j)];
            if (j > 0 && position[id] == position[childIds[m.firstNode + uint32_t(j) - 1]] + 1) return 0;
            return uint64_t(address[id]) + 1;
        };
        std::vector<uint64_t> hist(65, 0);
        uint64_t maxCells = 0;
        bool anyLeaf = false;
        for (uint32_t d = 0; d < distinct; ++d) {
            const OctreeView::ChildMasks m = tree.childMasks(L, firsts[d]);
            anyLeaf = anyLeaf || m.leaf != 0;
            maxCells = std::max(maxCells, cells[size_t(L)][firsts[d]]);
            const int k = popcount64(m.internal);
            for (int j = 0; j < k; ++j) ++hist[widthOf(valueOf(m, j))];
        }
        chooseClasses(hist, level);
        VDBVOX_CHECK(level.refWidths[(1 << level.tagBits) - 1] <= kDagMaxRefWidth, "DAG level ", L - 1,
                     " is too large for 32-bit references");
        level.hasLeafFlag = anyLeaf ? 1 : 0;
        level.countBits = ranked ? uint8_t(widthOf(maxCells)) : 0;
        const uint32_t classes = 1u << level.tagBits;
        Pool& pool = pools[size_t(L)];
        BitWriter out{pool};
        std::vector<uint32_t> nextAddress(distinct);
        for (uint32_t d = 0; d < distinct; ++d) {
            VDBVOX_CHECK(out.bit < UINT32_MAX, "DAG level ", L, " exceeds 2^32 bits");
            nextAddress[d] = uint32_t(out.bit);
            const uint32_t i = firsts[d];
            const OctreeView::ChildMasks m = tree.childMasks(L, i);
            out.put(m.internal, 8);
            if (level.hasLeafFlag) {
                out.put(m.leaf != 0, 1);
                if (m.leaf) out.put(m.leaf, 8);
            }
            out.put(cells[size_t(L)][i], level.countBits);
            // The tags of every reference, then their values.
            const int k = popcount64(m.internal);
            uint64_t values[8];
            uint32_t tags[8];
            for (int j = 0; j < k; ++j) {
                values[j] = valueOf(m, j);
                tags[j] = 0;
                while (widthOf(values[j]) > level.refWidths[tags[j]]) ++tags[j];
                VDBVOX_CHECK(tags[j] < classes, "DAG reference classes do not cover a value");
                out.put(tags[j], level.tagBits);
            }
            for (int j = 0; j < k; ++j) out.put(values[j], level.refWidths[tags[j]]);
        }
        VDBVOX_CHECK(out.bit < UINT32_MAX, "DAG level ", L, " exceeds 2^32 bits");
        level.poolBits = out.bit;
        pool.push_back(0u); // the padding word: every field reads two words
        level.nodeCount = distinct;
        address = std::move(nextAddress);
        position.resize(distinct);
        for (uint32_t d = 0; d < distinct; ++d) position[d] = d;
    };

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
        std::vector<uint32_t>& firsts = firstsOf[size_t(L)];
        shareIdentical(n, hash, same, ids[size_t(L)], firsts);
        hash = {};
        h.levels[L].nodeCount = uint32_t(firsts.size());
        h.levels[L].instances = n;
        if (L == 2) {
            level2Masks.resize(firsts.size());
            for (size_t d = 0; d < firsts.size(); ++d) level2Masks[d] = voxelMasks[firsts[d]];
            if (depth == 2) {
                std::vector<uint32_t> order(firsts.size());
                for (uint32_t d = 0; d < order.size(); ++d) order[d] = d;
                codeLevel2(order);
            }
            continue;
        }
        if (L == 3) {
            // Level 2 in order of how many level-3 nodes name each record.
            std::vector<uint64_t> named(h.levels[2].nodeCount, 0);
            for (const uint32_t i : firsts) {
                const OctreeView::ChildMasks m = tree.childMasks(3, i);
                const int k = popcount64(m.internal);
                for (int j = 0; j < k; ++j) ++named[ids[2][m.firstNode + uint32_t(j)]];
            }
            std::vector<uint32_t> order(named.size());
            for (uint32_t d = 0; d < order.size(); ++d) order[d] = d;
            std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return named[a] > named[b]; });
            codeLevel2(order);
        }
        codeLevel(L);
        ids[size_t(L - 1)] = {};
        firstsOf[size_t(L - 1)] = {};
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
    auto walk = [&](auto&& self, int level, uint32_t address, uint64_t key) -> void {
        const DagView::Node n = view.decode(level, address);
        const int b = level - 1;
        DagView::RefCursor at = DagView::refsOf(n);
        uint32_t child = 0;
        for (int c = 0; c < 8; ++c) {
            const uint64_t childKey = key | (uint64_t(c) << (3 * b));
            if (n.leaf & (1u << c)) {
                fn(childKey, b, view.colourOf(rank++));
            } else if (n.internal & (1u << c)) {
                if (level == 2) {
                    const uint32_t mask = uint32_t(view.level2Masks(address) >> (8 * c)) & 0xffu;
                    for (int v = 0; v < 8; ++v)
                        if (mask & (1u << v)) fn(childKey | uint64_t(v), 0, view.colourOf(rank++));
                } else {
                    child = view.readChild(level, at, child);
                    self(self, level - 1, child, childKey);
                }
            }
        }
    };
    walk(walk, int(h.depth), 0u, 0u);
}

} // namespace vdbvox::dag
