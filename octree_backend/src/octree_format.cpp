// octree_format.cpp — .mxo read/write and buffer validation (host).
#include "octree_format.h"

#include "octree_builder.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/morton.h"
#include "vdbvox/volume/normal_field.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <cstdint>
#include <limits>

#include <tbb/parallel_invoke.h>

namespace vdbvox::octree {

namespace {

constexpr char kMagic[8] = {'V', 'X', 'M', 'X', 'O', '\r', '\n', '\x1a'};
constexpr uint32_t kEndianMark = 0x01020304u;

#pragma pack(push, 1)
/// The fields both versions share, at the start of the file.
struct FileHeaderStart {
    char magic[8];
    uint32_t version;
    uint32_t endianMark;
    uint32_t headerBytes;
    uint32_t flags;
    double voxelSize;
    double origin[3];
};
struct FileHeaderEnd {
    uint64_t payloadBytes;
    uint64_t payloadChecksum;
    uint64_t headerChecksum; ///< over every byte of the header before this field
};
/// Version 2: the start, the extent, the end.
struct FileHeader {
    FileHeaderStart start;
    int32_t extentMin[3];
    int32_t extentMax[3];
    FileHeaderEnd end;
};
#pragma pack(pop)
static_assert(sizeof(FileHeader) == kFileHeaderBytes);
static_assert(sizeof(FileHeaderStart) + sizeof(FileHeaderEnd) == kFileHeaderBytesV1);

std::string at(size_t offset, const std::string& what)
{
    return detail::concat("byte ", offset, ": ", what);
}

/// Grows [lo, hi] (relative to the cube's corner) to the voxels of node
/// `node` at `level`, whose cube starts at `corner`.  A node whose whole
/// cube already lies inside [lo, hi] cannot move any face, so it is skipped:
/// the search visits the nodes along the box's six faces, not every cell
/// (a 4096^3 surface has 57 M cells; its faces meet a few thousand nodes).
/// The structure must be valid (every node has a child).
void growBounds(const OctreeView& v, int level, uint32_t node, const int64_t corner[3], int64_t lo[3], int64_t hi[3])
{
    const int64_t size = int64_t(1) << level;
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && corner[a] >= lo[a] && corner[a] + size - 1 <= hi[a];
    if (inside) return;
    const int64_t half = size / 2;
    for (int c = 0; c < 8; ++c) {
        const OctreeView::ChildRef ch = v.child(level, node, c);
        if (ch.kind == OctreeView::Child::Empty) continue;
        const int64_t at[3] = {corner[0] + (c & 1) * half, corner[1] + ((c >> 1) & 1) * half,
                               corner[2] + ((c >> 2) & 1) * half};
        if (ch.kind == OctreeView::Child::Node) {
            growBounds(v, level - 1, ch.index, at, lo, hi);
            continue;
        }
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], at[a]);
            hi[a] = std::max(hi[a], at[a] + half - 1);
        }
    }
}

} // namespace

std::string validateBuffer(const uint8_t* data, size_t size, size_t fileOffset)
{
    if (size < sizeof(OctreeHeader)) return at(fileOffset + 0, "octree buffer shorter than its header");
    if (size % 8 != 0) return at(fileOffset + size, "octree buffer size is not a multiple of 8");
    OctreeHeader h;
    std::memcpy(&h, data, sizeof h);
    if (h.bufferBytes != size)
        return at(fileOffset + offsetof(OctreeHeader, bufferBytes),
                  detail::concat("buffer size field says ", h.bufferBytes, " but the payload has ", size));
    if (h.depth < 1 || h.depth > uint32_t(kOctreeMaxDepth))
        return at(fileOffset + offsetof(OctreeHeader, depth),
                  detail::concat("depth ", h.depth, " is outside 1..", kOctreeMaxDepth));
    const int depth = int(h.depth);
    if ((h.flags & ~uint32_t(kOctreeEmpty | kOctreeRootIsLeaf)) != 0 ||
        (h.flags & kOctreeEmpty && h.flags & kOctreeRootIsLeaf))
        return at(fileOffset + offsetof(OctreeHeader, flags), detail::concat("unknown flags 0x", std::hex, h.flags));
    const int64_t edge = int64_t(1) << depth;
    for (int a = 0; a < 3; ++a)
        if (int64_t(h.origin[a]) + edge - 1 > std::numeric_limits<int32_t>::max())
            return at(fileOffset + offsetof(OctreeHeader, origin), "the cube overflows 32-bit coordinates");
    const size_t headerEnd = alignUp(sizeof(OctreeHeader), 8);
    auto levelsUnused = [&]() {
        for (int L = 0; L <= kOctreeMaxDepth; ++L) {
            const OctreeLevel& l = h.levels[L];
            if (l.nodeCount || l.leafCount || l.groupsOffset || l.coloursOffset || l.leavesOffset) return false;
        }
        return true;
    };
    if (h.flags & (kOctreeEmpty | kOctreeRootIsLeaf)) {
        if (size != headerEnd || !levelsUnused())
            return at(fileOffset + offsetof(OctreeHeader, levels), "a trivial tree carries node levels");
        if (h.flags & kOctreeEmpty) {
            if (h.activeVoxels != 0)
                return at(fileOffset + offsetof(OctreeHeader, activeVoxels), "an empty tree claims voxels");
            return {};
        }
        if ((h.rootColour & 0xffu) == 0)
            return at(fileOffset + offsetof(OctreeHeader, rootColour), "root colour is empty");
        if (h.activeVoxels != uint64_t(1) << (3 * depth))
            return at(fileOffset + offsetof(OctreeHeader, activeVoxels), "a full tree's voxel count is wrong");
        for (int a = 0; a < 3; ++a)
            if (h.boundsMin[a] != h.origin[a] || int64_t(h.boundsMax[a]) != int64_t(h.origin[a]) + edge - 1)
                return at(fileOffset + offsetof(OctreeHeader, boundsMin), "bounds of a full tree are not its cube");
        return {};
    }
    for (int L = depth + 1; L <= kOctreeMaxDepth; ++L) {
        const OctreeLevel& l = h.levels[L];
        if (l.nodeCount || l.leafCount || l.groupsOffset || l.coloursOffset || l.leavesOffset)
            return at(fileOffset + offsetof(OctreeHeader, levels) + sizeof(OctreeLevel) * size_t(L),
                      "level beyond the depth is used");
    }
    if (h.levels[0].nodeCount || h.levels[0].leafCount || h.levels[0].groupsOffset)
        return at(fileOffset + offsetof(OctreeHeader, levels), "level 0 (voxels) cannot hold nodes");

    // The layout is canonical: levels from the root down, each with its
    // groups, node colours and leaf colours, packed and 8-byte aligned.  Check
    // every count against the bytes left before trusting any offset.
    size_t offset = headerEnd;
    uint64_t expectedNodes = 1; // the root
    uint64_t voxels = 0;
    for (int L = depth; L >= 1; --L) {
        const OctreeLevel& l = h.levels[L];
        const size_t field = offsetof(OctreeHeader, levels) + sizeof(OctreeLevel) * size_t(L);
        if (l.nodeCount != expectedNodes)
            return at(fileOffset + field,
                      detail::concat("level ", L, " has ", l.nodeCount, " nodes but its parents have ", expectedNodes,
                                     " node children"));
        const uint64_t groupBytes = alignUp(size_t((uint64_t(l.nodeCount) + 7) / 8 * sizeof(OctreeGroup)), 8);
        const uint64_t colourBytes = alignUp(size_t(l.nodeCount) * 4, 8);
        if (uint64_t(l.leafCount) > size / 4)
            return at(fileOffset + field, detail::concat("level ", L, " leaf count too large"));
        const uint64_t leafBytes = alignUp(size_t(l.leafCount) * 4, 8);
        if (l.groupsOffset != offset || l.coloursOffset != offset + groupBytes ||
            l.leavesOffset != offset + groupBytes + colourBytes)
            return at(fileOffset + field, detail::concat("level ", L, " arrays are not where the layout puts them"));
        if (groupBytes + colourBytes + leafBytes > size - offset)
            return at(fileOffset + field, detail::concat("level ", L, " arrays run past the end of the buffer"));

        const auto* groups = reinterpret_cast<const OctreeGroup*>(data + l.groupsOffset);
        const auto* nodeColours = reinterpret_cast<const uint32_t*>(data + l.coloursOffset);
        const auto* leafColours = reinterpret_cast<const uint32_t*>(data + l.leavesOffset);
        uint64_t internalSeen = 0, leafSeen = 0;
        const uint32_t groupCount = (l.nodeCount + 7) / 8;
        for (uint32_t g = 0; g < groupCount; ++g) {
            const OctreeGroup& gr = groups[g];
            const size_t gOff = l.groupsOffset + size_t(g) * sizeof(OctreeGroup);
            if (gr.internalBase != internalSeen || gr.leafBase != leafSeen)
                return at(fileOffset + gOff, detail::concat("level ", L, " group ", g, " prefix counts are wrong"));
            for (int j = 0; j < 8; ++j) {
                const uint32_t node = g * 8 + uint32_t(j);
                const uint8_t im = uint8_t(gr.internalMasks >> (8 * j)), lm = uint8_t(gr.leafMasks >> (8 * j));
                if (node >= l.nodeCount) {
                    if (im || lm) return at(fileOffset + gOff, "padding after the last node has children");
                    continue;
                }
                if (im & lm)
                    return at(fileOffset + gOff,
                              detail::concat("node ", node, " of level ", L, " has a child both leaf and node"));
                if ((im | lm) == 0)
                    return at(fileOffset + gOff, detail::concat("node ", node, " of level ", L, " has no children"));
                if (L == 1 && im)
                    return at(fileOffset + gOff, "a level-1 node has node children (its children are voxels)");
                if ((nodeColours[node] & 0xffu) == 0)
                    return at(fileOffset + l.coloursOffset + 4 * size_t(node), "a node's aggregated colour is empty");
                const uint64_t leafStart = leafSeen;
                internalSeen += uint64_t(popcount64(im));
                leafSeen += uint64_t(popcount64(lm));
                if (leafSeen > l.leafCount)
                    return at(fileOffset + field,
                              detail::concat("level ", L, " leaf masks need more colours than its ", l.leafCount));
                if (lm == 0xffu) {
                    bool same = true;
                    for (int c = 1; c < 8; ++c) same = same && leafColours[leafStart + c] == leafColours[leafStart];
                    if (same)
                        return at(fileOffset + gOff,
                                  detail::concat("node ", node, " of level ", L,
                                                 " has eight identical leaves: the tree is not minimal"));
                }
            }
        }
        if (leafSeen != l.leafCount)
            return at(fileOffset + field, detail::concat("level ", L, " stores ", l.leafCount,
                                                         " leaf colours but its masks use ", leafSeen));
        for (uint32_t i = 0; i < l.leafCount; ++i)
            if ((leafColours[i] & 0xffu) == 0)
                return at(fileOffset + l.leavesOffset + 4 * size_t(i), "a leaf colour is empty");
        voxels += uint64_t(l.leafCount) << (3 * (L - 1));
        expectedNodes = internalSeen;
        offset += groupBytes + colourBytes + leafBytes;
    }
    if (expectedNodes != 0)
        return at(fileOffset + offsetof(OctreeHeader, levels), "level-1 nodes point to deeper nodes");
    if (offset != size) return at(fileOffset + offset, "bytes after the last level");
    if (voxels != h.activeVoxels)
        return at(fileOffset + offsetof(OctreeHeader, activeVoxels),
                  detail::concat("header says ", h.activeVoxels, " voxels, the tree holds ", voxels));

    // Bounds: recompute from the tree (the structure is now known to be sound).
    const OctreeView v = OctreeView::over(data, h);
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    const int64_t root[3] = {0, 0, 0};
    growBounds(v, depth, 0, root, lo, hi);
    for (int a = 0; a < 3; ++a)
        if (lo[a] + h.origin[a] != h.boundsMin[a] || hi[a] + h.origin[a] != h.boundsMax[a])
            return at(fileOffset + offsetof(OctreeHeader, boundsMin), "bounds do not match the voxels");
    return {};
}

int depthCovering(const CoordBBox& extent)
{
    const int64_t longest = std::max({extent.dim(0), extent.dim(1), extent.dim(2)});
    int depth = 1;
    while ((int64_t(1) << depth) < longest) ++depth;
    return depth;
}

void writeFile(const std::string& path, OctreeWords buffer, const Transform& xform, const CoordBBox& extent,
               const NormalField* normals, const std::function<void()>& beforeCommit)
{
    FileHeader fh{};
    std::memcpy(fh.start.magic, kMagic, sizeof kMagic);
    fh.start.version = normals ? kFileVersion : 2;
    fh.start.endianMark = kEndianMark;
    fh.start.headerBytes = uint32_t(kFileHeaderBytes);
    fh.start.voxelSize = xform.voxelSize();
    fh.start.origin[0] = xform.origin().x;
    fh.start.origin[1] = xform.origin().y;
    fh.start.origin[2] = xform.origin().z;
    for (int a = 0; a < 3; ++a) {
        fh.extentMin[a] = extent.min[a];
        fh.extentMax[a] = extent.max[a];
    }
    fh.end.payloadBytes = buffer.bytes();
    fh.end.payloadChecksum = checksum64(buffer.data, size_t(fh.end.payloadBytes));
    fh.end.headerChecksum = checksum64(&fh, offsetof(FileHeader, end) + offsetof(FileHeaderEnd, headerChecksum));
    AtomicFileWriter out(path);
    out.writePod(fh);
    out.write(buffer.data, size_t(fh.end.payloadBytes));
    if (normals) {
        std::vector<uint8_t> section;
        appendNormalSection(section, *normals);
        out.write(section.data(), section.size());
    }
    if (beforeCommit) beforeCommit();
    out.commit();
}

bool hasMagic(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    char magic[sizeof kMagic] = {};
    return in.read(magic, sizeof magic) && std::memcmp(magic, kMagic, sizeof kMagic) == 0;
}

LoadedTree readFile(std::shared_ptr<const MappedFile> file, Transform& xform, CoordBBox& extent,
                    std::shared_ptr<const NormalField>* normals)
{
    const std::string path = file->path();
    BinaryReader in(std::move(file));
    const FileHeaderStart fs = in.readPod<FileHeaderStart>("the .mxo header");
    if (std::memcmp(fs.magic, kMagic, sizeof kMagic) != 0)
        in.fail(0, "not a vdbvox octree file (.mxo): wrong magic number");
    if (fs.endianMark != kEndianMark)
        in.fail(offsetof(FileHeaderStart, endianMark),
                "written on a machine of the other byte order, which this build does not read");
    if (fs.version < 1 || fs.version > kFileVersion)
        in.fail(offsetof(FileHeaderStart, version),
                detail::concat("format version ", fs.version, " is not supported (this build reads versions 1 to ",
                               kFileVersion, ")"));
    const size_t headerBytes = fs.version == 1 ? kFileHeaderBytesV1 : kFileHeaderBytes;
    if (fs.headerBytes != headerBytes)
        in.fail(offsetof(FileHeaderStart, headerBytes),
                detail::concat("header size ", fs.headerBytes, " is not ", headerBytes, " (version ", fs.version, ")"));
    int32_t extentMin[3] = {0, 0, 0}, extentMax[3] = {0, 0, 0};
    if (fs.version >= 2) {
        in.read(extentMin, sizeof extentMin, "the extent minimum");
        in.read(extentMax, sizeof extentMax, "the extent maximum");
    }
    const size_t endOffset = in.offset();
    const FileHeaderEnd fe = in.readPod<FileHeaderEnd>("the .mxo header");
    if (checksum64(in.data(), endOffset + offsetof(FileHeaderEnd, headerChecksum)) != fe.headerChecksum)
        in.fail(endOffset + offsetof(FileHeaderEnd, headerChecksum),
                "header checksum mismatch: the header is corrupted");
    if (!(fs.voxelSize > 0.0) || !std::isfinite(fs.voxelSize))
        in.fail(offsetof(FileHeaderStart, voxelSize), detail::concat("voxel size ", fs.voxelSize, " is not positive"));
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(fs.origin[a]))
            in.fail(offsetof(FileHeaderStart, origin) + 8 * size_t(a), "origin is not finite");
    const bool withNormals = fs.version >= 3;
    if (withNormals ? fe.payloadBytes > in.remaining() : fe.payloadBytes != in.remaining())
        in.fail(endOffset + offsetof(FileHeaderEnd, payloadBytes),
                detail::concat("header announces ", fe.payloadBytes, " payload bytes but ", in.remaining(),
                               " follow (file truncated or corrupted)"));
    const uint8_t* payload = in.data() + in.offset();
    // The checksum (one serial pass over the bytes) and the structure's
    // validation (which is safe on any bytes) run side by side; a checksum
    // mismatch is reported first, as the likelier cause.  Validated in place:
    // the payload starts at byte 80 or 104 of a mapping (page-aligned) or of
    // a heap copy, so its words are 8-byte aligned.
    static_assert(kFileHeaderBytes % 8 == 0 && kFileHeaderBytesV1 % 8 == 0);
    bool checksumMatches = false;
    std::string problem;
    tbb::parallel_invoke([&] { checksumMatches = checksum64(payload, size_t(fe.payloadBytes)) == fe.payloadChecksum; },
                         [&] {
                             if (fe.payloadBytes > 0 && fe.payloadBytes % 8 == 0)
                                 problem = validateBuffer(payload, size_t(fe.payloadBytes), headerBytes);
                         });
    if (!checksumMatches) in.fail(headerBytes, "octree data checksum mismatch: the file is corrupted");
    if (fe.payloadBytes == 0) in.fail(headerBytes, "the file holds no octree data after its header");
    if (fe.payloadBytes % 8 != 0) in.fail(headerBytes, "octree payload size is not a multiple of 8");
    if (!problem.empty()) throw Error(path + ": " + problem);
    OctreeHeader h;
    std::memcpy(&h, payload, sizeof h);
    const int32_t edge = int32_t(1) << h.depth;
    const CoordBBox cube(Coord(h.origin[0], h.origin[1], h.origin[2]),
                         Coord(h.origin[0] + edge - 1, h.origin[1] + edge - 1, h.origin[2] + edge - 1));
    if (fs.version == 1) {
        extent = cube;
    } else {
        // The cube is what an octree of this extent builds: it starts at the
        // extent's corner with the smallest covering edge, and every voxel
        // lies inside the extent.
        extent =
            CoordBBox(Coord(extentMin[0], extentMin[1], extentMin[2]), Coord(extentMax[0], extentMax[1], extentMax[2]));
        const size_t at = sizeof(FileHeaderStart);
        if (extent.empty()) in.fail(at, "the extent is empty");
        if (!(extent.min == cube.min) || depthCovering(extent) != int(h.depth))
            in.fail(at, detail::concat("the extent ", extent.dim(0), "x", extent.dim(1), "x", extent.dim(2),
                                       " does not match the octree's cube of ", edge, "^3 at its corner"));
        if (!(h.flags & kOctreeEmpty)) {
            const CoordBBox bounds(Coord(h.boundsMin[0], h.boundsMin[1], h.boundsMin[2]),
                                   Coord(h.boundsMax[0], h.boundsMax[1], h.boundsMax[2]));
            if (!extent.contains(bounds.min) || !extent.contains(bounds.max))
                in.fail(at, "voxels lie outside the file's extent");
        }
    }
    xform = Transform(fs.voxelSize, DVec3(fs.origin[0], fs.origin[1], fs.origin[2]));
    if (withNormals) {
        in.seek(headerBytes + size_t(fe.payloadBytes));
        std::shared_ptr<const NormalField> field = readNormalSection(in);
        if (normals) *normals = std::move(field);
    }
    return {in.file(), OctreeWords(reinterpret_cast<const uint64_t*>(payload), size_t(fe.payloadBytes / 8))};
}

} // namespace vdbvox::octree
