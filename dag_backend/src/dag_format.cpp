// dag_format.cpp — .svdag read/write and buffer validation (host).
#include "dag_format.h"

#include "dag_colours.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/mapped_file.h"
#include "vdbvox/base/math.h"
#include "vdbvox/volume/normal_field.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

namespace vdbvox::dag {

namespace {

constexpr char kMagic[8] = {'V', 'X', 'S', 'V', 'D', 'A', 'G', '\x1a'};
constexpr uint32_t kEndianMark = 0x01020304u;
constexpr uint32_t kFileHasNormals = 1u << 0;

#pragma pack(push, 1)
struct FileHeader {
    char magic[8];
    uint32_t version;
    uint32_t endianMark;
    uint32_t headerBytes;
    uint32_t flags; ///< kFileHasNormals
    double voxelSize;
    double origin[3];
    int32_t extentMin[3];
    int32_t extentMax[3];
    uint64_t payloadBytes;
    uint64_t payloadChecksum;
    uint64_t headerChecksum; ///< over every byte before this field
};
#pragma pack(pop)
static_assert(sizeof(FileHeader) == kFileHeaderBytes);

std::string at(size_t offset, const std::string& what)
{
    return detail::concat("byte ", offset, ": ", what);
}

/// A level's pool parsed: where each node starts and what it holds below.
struct ParsedLevel {
    std::vector<uint32_t> starts;     ///< address of each node (level 2: its index)
    std::vector<uint64_t> firstChild; ///< per node + 1: where its children start in `children`
    std::vector<uint32_t> children;   ///< node indices one level down, slot order
    std::vector<uint64_t> cells;
    std::vector<uint64_t> voxels;
    std::vector<uint64_t> multiplicity; ///< how many places of the tree hold the node
};

} // namespace

std::string validateBuffer(const uint8_t* data, size_t size, size_t fileOffset)
{
    if (size < sizeof(DagHeader)) return at(fileOffset, "DAG buffer shorter than its header");
    if (size % 8 != 0) return at(fileOffset + size, "DAG buffer size is not a multiple of 8");
    DagHeader h;
    std::memcpy(&h, data, sizeof h);
    auto field = [&](size_t offset) { return fileOffset + offset; };
    auto levelField = [&](int L) { return field(offsetof(DagHeader, levels) + sizeof(DagLevel) * size_t(L)); };
    if (h.bufferBytes != size)
        return at(field(offsetof(DagHeader, bufferBytes)),
                  detail::concat("buffer size field says ", h.bufferBytes, " but the payload has ", size));
    if (h.depth < uint32_t(kDagMinDepth) || h.depth > uint32_t(kDagMaxDepth))
        return at(field(offsetof(DagHeader, depth)),
                  detail::concat("depth ", h.depth, " is outside ", kDagMinDepth, "..", kDagMaxDepth));
    const int depth = int(h.depth);
    if ((h.flags & ~uint32_t(kDagEmpty | kDagRootIsLeaf)) != 0 || (h.flags & kDagEmpty && h.flags & kDagRootIsLeaf))
        return at(field(offsetof(DagHeader, flags)), detail::concat("unknown flags 0x", std::hex, h.flags));
    const int64_t edge = int64_t(1) << depth;
    for (int a = 0; a < 3; ++a)
        if (int64_t(h.origin[a]) + edge - 1 > std::numeric_limits<int32_t>::max())
            return at(field(offsetof(DagHeader, origin)), "the cube overflows 32-bit coordinates");
    if (!(h.flags & kDagEmpty))
        for (int a = 0; a < 3; ++a)
            if (h.boundsMin[a] < h.origin[a] || h.boundsMin[a] > h.boundsMax[a] ||
                int64_t(h.boundsMax[a]) > int64_t(h.origin[a]) + edge - 1)
                return at(field(offsetof(DagHeader, boundsMin)), "the bounds are not a box inside the cube");

    // The layout is canonical: pools root first, then palette, blocks and
    // stream, each where the one before ends.
    uint64_t offset = alignUp(sizeof(DagHeader), 8);
    auto poolBytes = [](int L, const DagLevel& l) -> uint64_t {
        return L == 2 ? dagLevel2Bytes(l.nodeCount) : alignUp(dagStreamWords(l.poolBits) * 4, 8);
    };
    for (int L = 0; L <= kDagMaxDepth; ++L) {
        const DagLevel& l = h.levels[L];
        const bool pooled = L >= kDagMinDepth && L <= depth;
        if (!pooled && (l.nodesOffset || l.poolBits || l.countBits || l.hasLeafFlag || l.tagBits ||
                        (L != 1 && (l.nodeCount || l.instances))))
            return at(levelField(L), detail::concat("level ", L, " cannot hold a node pool"));
        if (l.reserved || l.reserved2) return at(levelField(L), "reserved level fields are not zero");
        if (L == 2 && (l.poolBits || l.countBits || l.hasLeafFlag || l.tagBits))
            return at(levelField(L), "level 2's records carry no stream fields");
    }
    for (int L = depth; L >= kDagMinDepth; --L) {
        const DagLevel& l = h.levels[L];
        const bool empty = L == 2 ? l.nodeCount == 0 : l.poolBits == 0;
        if (empty) {
            if (l.nodesOffset || l.nodeCount || l.instances || l.poolBits)
                return at(levelField(L), detail::concat("level ", L, " has nodes but no pool"));
            continue;
        }
        if (l.nodesOffset != offset)
            return at(levelField(L), detail::concat("level ", L, " pool is not where the layout puts it"));
        if (L > 2 && l.poolBits >= UINT32_MAX)
            return at(levelField(L), detail::concat("level ", L, " pool exceeds 2^32 bits"));
        if (poolBytes(L, l) > size - offset)
            return at(levelField(L), detail::concat("level ", L, " pool runs past the end of the buffer"));
        offset += poolBytes(L, l);
    }
    const DagColours& col = h.colours;
    const size_t colField = field(offsetof(DagHeader, colours));
    if (col.paletteOffset != offset) return at(colField, "the palette is not where the layout puts it");
    if (uint64_t(col.paletteCount) * 4 > size - offset) return at(colField, "the palette runs past the buffer");
    offset += alignUp(uint64_t(col.paletteCount) * 4, 8);
    if (col.blocksOffset != offset) return at(colField, "the colour blocks are not where the layout puts them");
    if (col.blockCount > (size - offset) / 8) return at(colField, "the colour blocks run past the buffer");
    offset += col.blockCount * 8;
    if (col.streamOffset != offset) return at(colField, "the colour stream is not where the layout puts it");
    if (col.streamWords > (size - offset) / 4) return at(colField, "the colour stream runs past the buffer");
    offset += alignUp(col.streamWords * 4, 8);
    if (offset != size) return at(field(offset), "bytes after the colour stream");

    const auto* palette = reinterpret_cast<const uint32_t*>(data + col.paletteOffset);
    for (uint32_t i = 0; i < col.paletteCount; ++i) {
        if ((palette[i] & 0xffu) == 0) return at(field(col.paletteOffset + 4 * i), "a palette colour is empty");
        if (i > 0 && palette[i] <= palette[i - 1])
            return at(field(col.paletteOffset + 4 * i), "the palette is not strictly ascending");
    }
    if (col.paletteBits != bitsFor(col.paletteCount))
        return at(colField, detail::concat("palette of ", col.paletteCount, " colours needs ",
                                           bitsFor(col.paletteCount), " bits, not ", col.paletteBits));
    const size_t cellField = field(offsetof(DagHeader, cellCount));
    if (h.flags & kDagEmpty) {
        if (h.cellCount || h.activeVoxels || col.paletteCount || offset != alignUp(sizeof(DagHeader), 8))
            return at(cellField, "an empty DAG carries cells or colours");
        return {};
    }
    if (col.paletteCount == 0 || uint64_t(col.paletteCount) > h.cellCount)
        return at(colField, detail::concat("palette of ", col.paletteCount, " colours for ", h.cellCount, " cells"));
    if (h.flags & kDagRootIsLeaf) {
        if (h.cellCount != 1 || col.paletteCount != 1 || palette[0] != h.rootColour || col.blockCount)
            return at(cellField, "a one-cell DAG must hold its root colour alone");
        if (h.activeVoxels != uint64_t(1) << (3 * depth))
            return at(field(offsetof(DagHeader, activeVoxels)), "a full DAG's voxel count is wrong");
        for (int L = kDagMinDepth; L <= depth; ++L)
            if (h.levels[L].nodeCount || h.levels[L].poolBits) return at(levelField(L), "a one-cell DAG carries nodes");
        return {};
    }

    // Geometry, bottom-up: every node parsed, every child reference a node
    // one level down (by index: "the next node" is the previous child's
    // index + 1), every stored count recomputed, every field canonical.
    const DagView geometry = DagView::over(data, h);
    const bool ranked = col.paletteCount > 1;
    std::vector<ParsedLevel> levels(size_t(depth) + 1);
    for (int L = kDagMinDepth; L <= depth; ++L) {
        const DagLevel& l = h.levels[L];
        ParsedLevel& out = levels[size_t(L)];
        const uint64_t childVoxels = uint64_t(1) << (3 * (L - 1));
        if (L == 2) {
            const uint64_t leafAt = l.nodesOffset + 8 * uint64_t(l.nodeCount);
            for (uint32_t i = 0; i < l.nodeCount; ++i) {
                const size_t nodeAt = field(l.nodesOffset + 8 * uint64_t(i));
                const uint64_t vm = geometry.level2Masks(i);
                const uint32_t leaf = geometry.level2Leaf(i);
                const uint32_t internal = DagView::internalOf(vm);
                if (internal & leaf) return at(field(leafAt + i), "a node has a child both leaf and node");
                if ((internal | leaf) == 0) return at(nodeAt, "a node has no children");
                out.starts.push_back(i);
                out.cells.push_back(uint64_t(popcount64(leaf) + popcount64(vm)));
                out.voxels.push_back(uint64_t(popcount64(leaf)) * childVoxels + uint64_t(popcount64(vm)));
            }
            for (uint64_t b = leafAt + l.nodeCount; b < l.nodesOffset + dagLevel2Bytes(l.nodeCount); ++b)
                if (data[b]) return at(field(b), "level 2's padding is not zero");
            continue;
        }
        const ParsedLevel& lower = levels[size_t(L - 1)];
        out.firstChild.push_back(0);
        std::vector<uint8_t> referenced(lower.starts.size(), 0);
        if (l.tagBits > 2) return at(levelField(L), "more than 4 reference classes");
        const uint32_t classes = 1u << l.tagBits;
        for (uint32_t k = 0; k < uint32_t(kDagMaxRefClasses); ++k) {
            const bool used = k < classes;
            if ((used && l.refWidths[k] > kDagMaxRefWidth) || (!used && l.refWidths[k]) ||
                (used && k > 0 && l.refWidths[k] <= l.refWidths[k - 1]))
                return at(levelField(L), "reference classes are not ascending widths of at most 32 bits");
        }
        if (l.hasLeafFlag > 1) return at(levelField(L), "the leaf flag field is not 0 or 1");
        if (!ranked && l.countBits) return at(levelField(L), "a one-colour DAG stores cell counts");
        if (l.countBits > 64) return at(levelField(L), "cell counts wider than 64 bits");
        const uint64_t streamAt = l.nodesOffset;
        auto bitField = [&](uint64_t bit) { return field(streamAt + bit / 8); };
        uint64_t bit = 0;
        bool anyLeaf = false;
        uint64_t maxCells = 0;
        while (bit < l.poolBits) {
            const uint64_t nodeBit = bit;
            const size_t nodeAt = bitField(bit);
            // Every field must end inside the pool.
            auto take = [&](uint32_t width, uint64_t& v) {
                if (width > l.poolBits - bit) return false;
                v = width > 32
                        ? uint64_t(geometry.bits(L, bit, 32)) | (uint64_t(geometry.bits(L, bit + 32, width - 32)) << 32)
                        : geometry.bits(L, bit, width);
                bit += width;
                return true;
            };
            uint64_t internal = 0, leaf = 0, flag = 0, stored = 0;
            if (!take(8, internal)) return at(nodeAt, "a node runs past the end of its level's pool");
            if (l.hasLeafFlag) {
                if (!take(1, flag)) return at(nodeAt, "a node runs past the end of its level's pool");
                if (flag && !take(8, leaf)) return at(nodeAt, "a node runs past the end of its level's pool");
                if (flag && !leaf) return at(nodeAt, "a node's leaf flag is set with no leaf children");
            }
            anyLeaf = anyLeaf || leaf;
            if (internal & leaf) return at(nodeAt, "a node has a child both leaf and node");
            if ((internal | leaf) == 0) return at(nodeAt, "a node has no children");
            if (!take(l.countBits, stored)) return at(nodeAt, "a node runs past the end of its level's pool");
            uint64_t cells = uint64_t(popcount64(leaf));
            uint64_t voxels = cells * childVoxels;
            const size_t firstChild = out.children.size();
            uint32_t previous = 0;
            uint64_t tagsOfNode[8];
            int k = 0;
            for (uint64_t m = internal; m; m &= m - 1u)
                if (!take(l.tagBits, tagsOfNode[k++]))
                    return at(nodeAt, "a node runs past the end of its level's pool");
            k = 0;
            for (uint64_t m = internal; m; m &= m - 1u) {
                const size_t refAt = bitField(bit);
                const uint64_t tag = tagsOfNode[k++];
                uint64_t value = 0;
                if (tag >= classes || !take(l.refWidths[tag], value))
                    return at(refAt, "a node runs past the end of its level's pool");
                if (tag > 0 && value < (uint64_t(1) << l.refWidths[tag - 1]))
                    return at(refAt, "a reference is not in its narrowest class");
                uint32_t child = 0;
                if (value == 0) {
                    if (out.children.size() == firstChild)
                        return at(refAt, "a node's first child reference says \"next\"");
                    child = previous + 1;
                    if (child >= lower.starts.size())
                        return at(refAt,
                                  detail::concat("the node after the previous child is past level ", L - 1, "'s pool"));
                } else {
                    const auto it = std::lower_bound(lower.starts.begin(), lower.starts.end(), value - 1);
                    if (it == lower.starts.end() || *it != value - 1)
                        return at(refAt,
                                  detail::concat("child reference ", value - 1, " is not a node of level ", L - 1));
                    child = uint32_t(it - lower.starts.begin());
                    if (out.children.size() > firstChild && child == previous + 1)
                        return at(refAt, "a reference to the next node is not coded as \"next\"");
                }
                referenced[child] = 1;
                out.children.push_back(child);
                previous = child;
                cells += lower.cells[child];
                voxels += lower.voxels[child];
            }
            if (l.countBits && stored != cells)
                return at(nodeAt, detail::concat("a node says ", stored, " cells lie below it, its children ", cells));
            maxCells = std::max(maxCells, cells);
            out.starts.push_back(uint32_t(nodeBit));
            out.firstChild.push_back(out.children.size());
            out.cells.push_back(cells);
            out.voxels.push_back(voxels);
        }
        if (bit != l.poolBits) return at(levelField(L), "the last node runs past the pool's bit count");
        // Canonical: the bits after the last node and the padding word are zero.
        const auto* words = reinterpret_cast<const uint32_t*>(data + streamAt);
        const uint64_t streamWords = dagStreamWords(l.poolBits);
        if ((l.poolBits & 31u) && (words[l.poolBits / 32] >> (l.poolBits & 31u)) != 0)
            return at(bitField(l.poolBits), "bits after a level's last node are not zero");
        for (uint64_t w = (l.poolBits + 31) / 32; w < alignUp(streamWords * 4, 8) / 4; ++w)
            if (words[w]) return at(field(streamAt + 4 * w), "a level's padding is not zero");
        if (uint8_t(anyLeaf) != l.hasLeafFlag)
            return at(levelField(L), "the leaf flag field does not match the level's nodes");
        uint32_t wantCount = 0;
        for (uint64_t v = maxCells; ranked && v; v >>= 1) ++wantCount;
        if (l.countBits != wantCount)
            return at(levelField(L),
                      detail::concat("cell counts take ", unsigned(l.countBits), " bits, the widest is ", wantCount));
        if (out.starts.size() != l.nodeCount)
            return at(levelField(L),
                      detail::concat("level ", L, " says ", l.nodeCount, " nodes, its pool holds ", out.starts.size()));
        for (size_t k = 0; k < referenced.size(); ++k)
            if (!referenced[k])
                return at(levelField(L - 1), detail::concat("node ", k, " of level ", L - 1, " is never referenced"));
    }
    // A reference into an empty level finds no node, and a node nobody
    // references is refused above, so the levels below the root are exactly
    // what it reaches.  The root is the one node on top.
    const ParsedLevel& top = levels[size_t(depth)];
    if (top.starts.size() != 1) return at(levelField(depth), "the root level must hold exactly one node");
    if (top.cells[0] != h.cellCount)
        return at(cellField, detail::concat("header says ", h.cellCount, " cells, the root holds ", top.cells[0]));
    if (top.voxels[0] != h.activeVoxels)
        return at(field(offsetof(DagHeader, activeVoxels)),
                  detail::concat("header says ", h.activeVoxels, " voxels, the root holds ", top.voxels[0]));
    // Instances before sharing, top-down.
    levels[size_t(depth)].multiplicity.assign(1, 1);
    uint64_t level1Instances = 0;
    std::vector<uint8_t> level1Masks(256, 0);
    for (int L = depth; L >= kDagMinDepth; --L) {
        ParsedLevel& pl = levels[size_t(L)];
        if (L > kDagMinDepth) levels[size_t(L - 1)].multiplicity.assign(levels[size_t(L - 1)].starts.size(), 0);
        uint64_t instances = 0;
        for (size_t k = 0; k < pl.starts.size(); ++k) {
            const uint64_t m = pl.multiplicity[k];
            instances += m;
            if (L == 2) {
                const uint64_t vm = geometry.level2Masks(uint32_t(k));
                level1Instances += m * uint64_t(popcount64(DagView::internalOf(vm)));
                for (int c = 0; c < 8; ++c) level1Masks[(vm >> (8 * c)) & 0xffu] = 1;
                continue;
            }
            for (uint64_t j = pl.firstChild[k]; j < pl.firstChild[k + 1]; ++j)
                levels[size_t(L - 1)].multiplicity[pl.children[j]] += m;
        }
        if (instances != h.levels[L].instances)
            return at(levelField(L), detail::concat("level ", L, " says ", h.levels[L].instances,
                                                    " nodes before sharing, the tree has ", instances));
    }
    // Canonical order: level 2 by how many level-3 nodes name a record
    // (most first), everything above in order of first appearance.
    if (depth >= 3) {
        std::vector<uint64_t> named(levels[2].starts.size(), 0);
        for (const uint32_t c : levels[3].children) ++named[c];
        for (size_t i = 1; i < named.size(); ++i)
            if (named[i] > named[i - 1])
                return at(levelField(2), "level 2's records are not in order of how often they are named");
    }
    level1Masks[0] = 0;
    if (h.levels[1].instances != level1Instances ||
        h.levels[1].nodeCount != uint32_t(std::count(level1Masks.begin(), level1Masks.end(), uint8_t(1))))
        return at(levelField(1), "level 1's node counts are wrong");

    // Colours: every block's data inside the stream, back to back, every
    // index inside its palette.
    const uint64_t cellCount = h.cellCount;
    const uint64_t wantBlocks = col.paletteCount > 1 ? (cellCount + kDagColourBlock - 1) / kDagColourBlock : 0;
    if (col.blockCount != wantBlocks)
        return at(colField, detail::concat(col.blockCount, " colour blocks for ", cellCount, " cells (expected ",
                                           wantBlocks, ")"));
    if (wantBlocks == 0) {
        if (col.streamWords) return at(colField, "a one-colour DAG has a colour stream");
        return {};
    }
    if (col.streamWords < 1) return at(colField, "the colour stream lacks its padding word");
    const DagView view = DagView::over(data, h);
    const auto* blocks = reinterpret_cast<const uint64_t*>(data + col.blocksOffset);
    const uint64_t streamBits = (col.streamWords - 1) * 32;
    const uint32_t pbits = col.paletteBits;
    uint64_t expected = 0;
    for (uint64_t b = 0; b < wantBlocks; ++b) {
        const size_t blockAt = field(col.blocksOffset + 8 * b);
        const uint64_t d = blocks[b];
        const uint64_t bit = d & DagBlock::kOffsetMask;
        const uint32_t width = uint32_t(d >> DagBlock::kWidthShift) & 63u;
        const uint32_t n = uint32_t(std::min<uint64_t>(kDagColourBlock, cellCount - b * kDagColourBlock));
        if (bit != expected) return at(blockAt, "a colour block's data does not follow the previous block's");
        if (d >> 54) return at(blockAt, "a colour block descriptor has unknown bits set");
        uint64_t bits = 0;
        if (d & DagBlock::kDirect) {
            if (width != pbits || ((d >> DagBlock::kLocalShift) & 127u) != 0)
                return at(blockAt, "a direct colour block's index width is not the palette's");
            bits = uint64_t(n) * pbits;
            if (bits > streamBits - std::min(bit, streamBits))
                return at(blockAt, "a colour block runs past the colour stream");
            for (uint32_t i = 0; i < n; ++i)
                if (view.streamBits(bit + uint64_t(i) * pbits, pbits) >= col.paletteCount)
                    return at(blockAt, "a colour index is outside the palette");
        } else {
            const uint32_t locals = (uint32_t(d >> DagBlock::kLocalShift) & 127u) + 1u;
            if (locals > n || width != bitsFor(locals))
                return at(blockAt, "a colour block's local palette does not match its index width");
            bits = uint64_t(locals) * pbits + uint64_t(n) * width;
            if (bits > streamBits - std::min(bit, streamBits))
                return at(blockAt, "a colour block runs past the colour stream");
            for (uint32_t k = 0; k < locals; ++k)
                if (view.streamBits(bit + uint64_t(k) * pbits, pbits) >= col.paletteCount)
                    return at(blockAt, "a local palette entry is outside the palette");
            const uint64_t first = bit + uint64_t(locals) * pbits;
            for (uint32_t i = 0; i < n; ++i)
                if (view.streamBits(first + uint64_t(i) * width, width) >= locals)
                    return at(blockAt, "a colour index is outside its block's local palette");
        }
        expected = bit + bits;
    }
    if ((expected + 31) / 32 + 1 != col.streamWords)
        return at(colField, "the colour stream is longer than its blocks need");
    return {};
}

void writeFile(const std::string& path, const Buffer& buffer, const Transform& xform, const CoordBBox& extent,
               const NormalField* normals)
{
    FileHeader fh{};
    std::memcpy(fh.magic, kMagic, sizeof kMagic);
    fh.version = kFileVersion;
    fh.endianMark = kEndianMark;
    fh.headerBytes = uint32_t(kFileHeaderBytes);
    fh.flags = normals ? kFileHasNormals : 0u;
    fh.voxelSize = xform.voxelSize();
    fh.origin[0] = xform.origin().x;
    fh.origin[1] = xform.origin().y;
    fh.origin[2] = xform.origin().z;
    for (int a = 0; a < 3; ++a) {
        fh.extentMin[a] = extent.min[a];
        fh.extentMax[a] = extent.max[a];
    }
    fh.payloadBytes = buffer.size() * 8;
    fh.payloadChecksum = checksum64(buffer.data(), size_t(fh.payloadBytes));
    fh.headerChecksum = checksum64(&fh, offsetof(FileHeader, headerChecksum));
    AtomicFileWriter out(path);
    out.writePod(fh);
    out.write(buffer.data(), size_t(fh.payloadBytes));
    if (normals) {
        std::vector<uint8_t> section;
        appendNormalSection(section, *normals);
        out.write(section.data(), section.size());
    }
    out.commit();
}

bool hasMagic(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    char magic[sizeof kMagic] = {};
    return in.read(magic, sizeof magic) && std::memcmp(magic, kMagic, sizeof kMagic) == 0;
}

Buffer readFile(const std::string& path, Transform& xform, CoordBBox& extent,
                std::shared_ptr<const NormalField>* normals)
{
    BinaryReader in(MappedFile::open(path, MappedFile::Mode::Read));
    const FileHeader fh = in.readPod<FileHeader>("the .svdag header");
    if (std::memcmp(fh.magic, kMagic, sizeof kMagic) != 0)
        in.fail(0, "not a vdbvox DAG file (.svdag): wrong magic number");
    if (fh.endianMark != kEndianMark)
        in.fail(offsetof(FileHeader, endianMark),
                "written on a machine of the other byte order, which this build does not read");
    if (fh.version == 1)
        in.fail(offsetof(FileHeader, version),
                "format version 1 (a development build's word-aligned DAG) is no longer read: convert the "
                "source again into .svdag (version 2)");
    if (fh.version != kFileVersion)
        in.fail(offsetof(FileHeader, version),
                detail::concat("format version ", fh.version, " is not supported (this build reads version ",
                               kFileVersion, ")"));
    if (fh.headerBytes != kFileHeaderBytes)
        in.fail(offsetof(FileHeader, headerBytes),
                detail::concat("header size ", fh.headerBytes, " is not ", kFileHeaderBytes));
    if (checksum64(in.data(), offsetof(FileHeader, headerChecksum)) != fh.headerChecksum)
        in.fail(offsetof(FileHeader, headerChecksum), "header checksum mismatch: the header is corrupted");
    if ((fh.flags & ~kFileHasNormals) != 0)
        in.fail(offsetof(FileHeader, flags), detail::concat("unknown flags 0x", std::hex, fh.flags));
    if (!(fh.voxelSize > 0.0) || !std::isfinite(fh.voxelSize))
        in.fail(offsetof(FileHeader, voxelSize), detail::concat("voxel size ", fh.voxelSize, " is not positive"));
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(fh.origin[a])) in.fail(offsetof(FileHeader, origin) + 8 * size_t(a), "origin is not finite");
    const bool withNormals = fh.flags & kFileHasNormals;
    if (withNormals ? fh.payloadBytes > in.remaining() : fh.payloadBytes != in.remaining())
        in.fail(offsetof(FileHeader, payloadBytes),
                detail::concat("header announces ", fh.payloadBytes, " payload bytes but ", in.remaining(),
                               " follow (file truncated or corrupted)"));
    if (fh.payloadBytes == 0 || fh.payloadBytes % 8 != 0)
        in.fail(kFileHeaderBytes, "the DAG payload is empty or not a multiple of 8 bytes");
    const uint8_t* payload = in.data() + in.offset();
    if (checksum64(payload, size_t(fh.payloadBytes)) != fh.payloadChecksum)
        in.fail(kFileHeaderBytes, "DAG data checksum mismatch: the file is corrupted");
    // Copied first, then validated: the words must be 8-byte aligned, and
    // what is checked is what the volume keeps.
    Buffer buffer(size_t(fh.payloadBytes / 8));
    std::memcpy(buffer.data(), payload, size_t(fh.payloadBytes));
    const std::string problem =
        validateBuffer(reinterpret_cast<const uint8_t*>(buffer.data()), size_t(fh.payloadBytes), kFileHeaderBytes);
    if (!problem.empty()) throw Error(path + ": " + problem);
    const DagHeader& h = headerOf(buffer);
    extent = CoordBBox(Coord(fh.extentMin[0], fh.extentMin[1], fh.extentMin[2]),
                       Coord(fh.extentMax[0], fh.extentMax[1], fh.extentMax[2]));
    const size_t extentAt = offsetof(FileHeader, extentMin);
    if (extent.empty()) in.fail(extentAt, "the extent is empty");
    const int64_t edge = int64_t(1) << h.depth;
    if (!(extent.min == Coord(h.origin[0], h.origin[1], h.origin[2])) ||
        std::max({extent.dim(0), extent.dim(1), extent.dim(2)}) > edge)
        in.fail(extentAt, detail::concat("the extent ", extent.dim(0), "x", extent.dim(1), "x", extent.dim(2),
                                         " does not start at the DAG's cube of ", edge, "^3 or is larger"));
    if (!(h.flags & kDagEmpty)) {
        const Coord lo(h.boundsMin[0], h.boundsMin[1], h.boundsMin[2]);
        const Coord hi(h.boundsMax[0], h.boundsMax[1], h.boundsMax[2]);
        if (!extent.contains(lo) || !extent.contains(hi)) in.fail(extentAt, "voxels lie outside the file's extent");
    }
    xform = Transform(fh.voxelSize, DVec3(fh.origin[0], fh.origin[1], fh.origin[2]));
    if (withNormals) {
        in.seek(kFileHeaderBytes + size_t(fh.payloadBytes));
        std::shared_ptr<const NormalField> field = readNormalSection(in);
        if (normals) *normals = std::move(field);
    } else if (in.offset() + fh.payloadBytes != in.size()) {
        in.fail(kFileHeaderBytes + size_t(fh.payloadBytes), "bytes after the DAG data");
    }
    return buffer;
}

} // namespace vdbvox::dag
