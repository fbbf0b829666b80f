// dense_volume.cpp — the dense backend and its .vxd file format (host).
// Byte layout: docs/FORMATS.md, section ".vxd".
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace vdbvox {

namespace {

constexpr char kMagic[8] = {'V', 'X', 'D', 'N', 'S', '\r', '\n', '\x1a'};
// Version 2 = version 1 + the normal section (normal_field.h) after the
// voxels; written only when the volume has stored normals, so a file
// without them stays readable by builds that know version 1 alone.
constexpr uint32_t kVersion = 2;
constexpr uint32_t kEndianMark = 0x01020304u;
constexpr uint32_t kHeaderBytes = 104;
// Largest dimension per axis a .vxd may declare: keeps every index in int32.
constexpr uint32_t kMaxDim = 1u << 30;

#pragma pack(push, 1)
struct FileHeader {
    char magic[8];
    uint32_t version;
    uint32_t endianMark;
    uint32_t headerBytes;
    uint32_t flags;
    int32_t extentMin[3];
    uint32_t dims[3];
    double voxelSize;
    double origin[3];
    uint64_t activeVoxels;
    uint64_t payloadChecksum;
    uint64_t headerChecksum; ///< over every byte before this field
};
#pragma pack(pop)
static_assert(sizeof(FileHeader) == kHeaderBytes, "FileHeader layout is the file format");

/// Whether erasing c can shrink `bounds`: only a voxel on one of its faces can.
bool onBoundary(const Coord& c, const CoordBBox& bounds)
{
    for (int a = 0; a < 3; ++a)
        if (c[a] == bounds.min[a] || c[a] == bounds.max[a]) return true;
    return false;
}

} // namespace

DenseVolume::DenseVolume(const CoordBBox& extent, const Transform& xform) : mExtent(extent)
{
    VDBVOX_CHECK(!extent.empty(), "a dense volume needs a non-empty extent");
    // The voxel count multiplied axis by axis against the limit: three axes
    // of 2^30 would overflow any 64-bit product.
    const uint64_t limit = std::numeric_limits<size_t>::max() / sizeof(uint32_t);
    uint64_t count = 1;
    for (int a = 0; a < 3; ++a) {
        VDBVOX_CHECK(extent.dim(a) <= int64_t(kMaxDim), "dense extent of ", extent.dim(a),
                     " voxels along an axis exceeds the limit of ", kMaxDim);
        VDBVOX_CHECK(count <= limit / uint64_t(extent.dim(a)), "dense extent ", extent.dim(0), "x", extent.dim(1), "x",
                     extent.dim(2), " is too large to address");
        count *= uint64_t(extent.dim(a));
    }
    setTransform(xform);
    mCount = count;
    mVoxels.assign(size_t(count), 0u);
}

DenseVolume::DenseVolume(const CoordBBox& extent, const Transform& xform, NoVoxels) : mExtent(extent)
{
    // Only load() makes one, after checking the dimensions against the file.
    mCount = uint64_t(extent.dim(0)) * uint64_t(extent.dim(1)) * uint64_t(extent.dim(2));
    setTransform(xform);
}

uint32_t* DenseVolume::writable()
{
    if (mMapped) {
        mVoxels.assign(mMapped, mMapped + mCount);
        mMapped = nullptr;
        mMapping.reset();
    }
    return mVoxels.data();
}

uint64_t DenseVolume::estimateBytes(const CoordBBox& extent)
{
    // Saturating: an extent whose voxel count overflows 64 bits needs more
    // than any machine has (and is refused by the memory check).
    uint64_t bytes = sizeof(uint32_t);
    for (int a = 0; a < 3; ++a) {
        const uint64_t d = uint64_t(extent.dim(a));
        if (d == 0) return 0;
        if (bytes > std::numeric_limits<uint64_t>::max() / d) return std::numeric_limits<uint64_t>::max();
        bytes *= d;
    }
    return bytes;
}

Rgba8 DenseVolume::getVoxel(const Coord& c) const
{
    if (!mExtent.contains(c)) return Rgba8();
    return Rgba8(voxels()[indexOf(c)]);
}

void DenseVolume::setVoxel(const Coord& c, Rgba8 value)
{
    VDBVOX_CHECK(mExtent.contains(c), "voxel (", c.x, ",", c.y, ",", c.z, ") is outside the dense extent [",
                 mExtent.min.x, ",", mExtent.min.y, ",", mExtent.min.z, "]..[", mExtent.max.x, ",", mExtent.max.y, ",",
                 mExtent.max.z, "]");
    value = value.normalized();
    uint32_t& slot = writable()[indexOf(c)];
    const bool wasActive = slot != 0;
    const bool isActive = value.packed() != 0;
    slot = value.packed();
    if (isActive && !wasActive) {
        ++mActiveCount;
        std::lock_guard<std::mutex> lock(mBoundsMutex);
        if (!mBoundsStale) mBounds.expand(c);
    } else if (!isActive && wasActive) {
        --mActiveCount;
        std::lock_guard<std::mutex> lock(mBoundsMutex);
        if (onBoundary(c, mBounds)) mBoundsStale = true; // may shrink the bounds: recomputed on demand
    }
}

void DenseVolume::insertBatch(const VoxelRecord* voxels, size_t count)
{
    for (size_t i = 0; i < count; ++i)
        if (!mExtent.contains(voxels[i].coord)) setVoxel(voxels[i].coord, voxels[i].value); // throws, names it
    // One lock for the batch instead of one per voxel.
    uint32_t* array = count ? writable() : nullptr;
    std::lock_guard<std::mutex> lock(mBoundsMutex);
    for (size_t i = 0; i < count; ++i) {
        const Rgba8 value = voxels[i].value.normalized();
        uint32_t& slot = array[indexOf(voxels[i].coord)];
        const bool wasActive = slot != 0, isActive = value.packed() != 0;
        slot = value.packed();
        if (isActive && !wasActive) {
            ++mActiveCount;
            if (!mBoundsStale) mBounds.expand(voxels[i].coord);
        } else if (!isActive && wasActive) {
            --mActiveCount;
            if (onBoundary(voxels[i].coord, mBounds)) mBoundsStale = true;
        }
    }
}

CoordBBox DenseVolume::bounds() const
{
    std::lock_guard<std::mutex> lock(mBoundsMutex);
    if (mBoundsStale) {
        mBounds = scanBounds();
        mBoundsStale = false;
    }
    return mBounds;
}

void DenseVolume::forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const
{
    // Memory order (x fastest): a cache-friendly sweep of the array.
    const int64_t nx = mExtent.dim(0), ny = mExtent.dim(1), nz = mExtent.dim(2);
    const uint32_t* array = voxels();
    size_t i = 0;
    for (int64_t z = 0; z < nz; ++z)
        for (int64_t y = 0; y < ny; ++y)
            for (int64_t x = 0; x < nx; ++x, ++i) {
                const uint32_t v = array[i];
                if (v != 0)
                    fn(Coord(int32_t(x + mExtent.min.x), int32_t(y + mExtent.min.y), int32_t(z + mExtent.min.z)),
                       Rgba8(v));
            }
}

CoordBBox DenseVolume::scanBounds() const
{
    // Row by row (x fastest in memory): a row's first and last set voxel
    // bound x; a row with any set voxel bounds y and z.
    CoordBBox b;
    const int64_t nx = mExtent.dim(0), ny = mExtent.dim(1), nz = mExtent.dim(2);
    for (int64_t z = 0; z < nz; ++z)
        for (int64_t y = 0; y < ny; ++y) {
            const uint32_t* row = voxels() + size_t((z * ny + y) * nx);
            int64_t first = 0;
            while (first < nx && row[first] == 0) ++first;
            if (first == nx) continue;
            int64_t last = nx - 1;
            while (row[last] == 0) --last;
            const int32_t cy = int32_t(y + mExtent.min.y), cz = int32_t(z + mExtent.min.z);
            b.expand(Coord(int32_t(first + mExtent.min.x), cy, cz));
            b.expand(Coord(int32_t(last + mExtent.min.x), cy, cz));
        }
    return b;
}

void DenseVolume::recount()
{
    uint64_t n = 0;
    const uint32_t* array = voxels();
    for (uint64_t i = 0; i < mCount; ++i) n += array[i] != 0 ? 1 : 0;
    mActiveCount = n;
    mBounds = scanBounds();
    mBoundsStale = false;
}

Statistics DenseVolume::statistics() const
{
    Statistics s = Volume::statistics();
    s.add("fill_fraction", double(mActiveCount) / double(mCount));
    s.add("mapped", isMapped() ? "yes" : "no");
    return s;
}

VolumeView DenseVolume::view() const
{
    DenseView v;
    v.data = voxels();
    v.origin = mExtent.min;
    v.nx = int32_t(mExtent.dim(0));
    v.ny = int32_t(mExtent.dim(1));
    v.nz = int32_t(mExtent.dim(2));
    v.activeBounds = bounds();
    return v;
}

void DenseVolume::save(const std::string& path) const
{
    FileHeader h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = normals() ? kVersion : 1;
    h.endianMark = kEndianMark;
    h.headerBytes = kHeaderBytes;
    h.flags = 0;
    for (int a = 0; a < 3; ++a) {
        h.extentMin[a] = mExtent.min[a];
        h.dims[a] = uint32_t(mExtent.dim(a));
    }
    h.voxelSize = transform().voxelSize();
    h.origin[0] = transform().origin().x;
    h.origin[1] = transform().origin().y;
    h.origin[2] = transform().origin().z;
    h.activeVoxels = mActiveCount;
    h.payloadChecksum = checksum64(voxels(), size_t(mCount) * sizeof(uint32_t));
    h.headerChecksum = checksum64(&h, offsetof(FileHeader, headerChecksum));

    AtomicFileWriter out(path);
    out.writePod(h);
    out.write(voxels(), size_t(mCount) * sizeof(uint32_t));
    if (normals()) {
        std::vector<uint8_t> section;
        appendNormalSection(section, *normals());
        out.write(section.data(), section.size());
    }
    out.commit();
}

bool DenseVolume::isDenseFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    char magic[sizeof kMagic] = {};
    return in.read(magic, sizeof magic) && std::memcmp(magic, kMagic, sizeof kMagic) == 0;
}

std::unique_ptr<DenseVolume> DenseVolume::load(const std::string& path, MappedFile::Mode mode)
{
    BinaryReader in(MappedFile::open(path, mode));
    FileHeader h = in.readPod<FileHeader>("the .vxd header");
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0)
        in.fail(0, "not a vdbvox dense file (.vxd): wrong magic number");
    if (h.endianMark != kEndianMark)
        in.fail(offsetof(FileHeader, endianMark), "written on a machine of the other byte order, "
                                                  "which this build does not read");
    if (h.version != 1 && h.version != kVersion)
        in.fail(offsetof(FileHeader, version),
                detail::concat("format version ", h.version, " is not supported (this build reads versions 1 and ",
                               kVersion, ")"));
    if (h.headerBytes != kHeaderBytes)
        in.fail(offsetof(FileHeader, headerBytes),
                detail::concat("header size ", h.headerBytes, " is not the expected ", kHeaderBytes));
    if (checksum64(&h, offsetof(FileHeader, headerChecksum)) != h.headerChecksum)
        in.fail(offsetof(FileHeader, headerChecksum), "header checksum mismatch: the header is corrupted");
    // The voxel count, checked axis by axis against what the file holds
    // before it is multiplied out (three dimensions of 2^30 would wrap a
    // 64-bit product around to a size that matches a small payload).
    const uint64_t payloadVoxels = in.remaining() / sizeof(uint32_t);
    uint64_t count = 1;
    for (int a = 0; a < 3; ++a) {
        if (h.dims[a] == 0 || h.dims[a] > kMaxDim)
            in.fail(offsetof(FileHeader, dims) + 4 * a,
                    detail::concat("dimension ", a, " is ", h.dims[a], ", expected 1..", kMaxDim));
        if (int64_t(h.extentMin[a]) + int64_t(h.dims[a]) - 1 > std::numeric_limits<int32_t>::max())
            in.fail(offsetof(FileHeader, extentMin) + 4 * a, "extent overflows 32-bit coordinates");
        if (count > payloadVoxels / h.dims[a])
            in.fail(kHeaderBytes,
                    detail::concat("payload holds ", in.remaining(), " bytes, fewer than the ", h.dims[0], "x",
                                   h.dims[1], "x", h.dims[2], " voxels need (file truncated or corrupted)"));
        count *= h.dims[a];
    }
    if (!(h.voxelSize > 0.0) || !std::isfinite(h.voxelSize))
        in.fail(offsetof(FileHeader, voxelSize), detail::concat("voxel size ", h.voxelSize, " is not positive"));
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(h.origin[a])) in.fail(offsetof(FileHeader, origin) + 8 * a, "origin is not finite");
    // Check the size before allocating: a hostile header cannot make us
    // allocate more than the file actually holds.
    const bool withNormals = h.version >= 2;
    if (count > in.remaining() / sizeof(uint32_t) ||
        (withNormals ? count * sizeof(uint32_t) > in.remaining() : count * sizeof(uint32_t) != in.remaining()))
        in.fail(kHeaderBytes,
                detail::concat("payload holds ", in.remaining(), " bytes but ", h.dims[0], "x", h.dims[1], "x",
                               h.dims[2], " voxels need ", count * 4, " (file truncated or corrupted)"));
    const uint8_t* payload = in.data() + in.offset();
    if (checksum64(payload, size_t(count) * sizeof(uint32_t)) != h.payloadChecksum)
        in.fail(kHeaderBytes, "voxel data checksum mismatch: the file is corrupted");

    const CoordBBox extent(Coord(h.extentMin[0], h.extentMin[1], h.extentMin[2]),
                           Coord(int32_t(h.extentMin[0] + int64_t(h.dims[0]) - 1),
                                 int32_t(h.extentMin[1] + int64_t(h.dims[1]) - 1),
                                 int32_t(h.extentMin[2] + int64_t(h.dims[2]) - 1)));
    std::unique_ptr<DenseVolume> vol(
        new DenseVolume(extent, Transform(h.voxelSize, DVec3(h.origin[0], h.origin[1], h.origin[2])), NoVoxels{}));
    // A mapping is used in place (the payload sits at byte 104 of a
    // page-aligned mapping, so it is aligned for uint32) unless a voxel of
    // alpha 0 holds colour bits, which the volume stores as 0: then, and for
    // a file read into memory, the voxels are copied and normalised.
    const auto* words = reinterpret_cast<const uint32_t*>(payload);
    bool clean = in.file() && in.file()->mapped() && reinterpret_cast<uintptr_t>(payload) % alignof(uint32_t) == 0;
    for (uint64_t i = 0; clean && i < count; ++i) clean = (words[i] & 0xffu) != 0 || words[i] == 0;
    if (clean) {
        vol->mMapping = in.file();
        vol->mMapped = words;
    } else {
        vol->mVoxels.resize(size_t(count));
        std::memcpy(vol->mVoxels.data(), payload, size_t(count) * sizeof(uint32_t));
        for (uint32_t& v : vol->mVoxels)
            if ((v & 0xffu) == 0) v = 0;
    }
    if (withNormals) {
        in.seek(kHeaderBytes + size_t(count) * sizeof(uint32_t));
        vol->setNormals(readNormalSection(in));
    }
    vol->recount();
    if (vol->mActiveCount != h.activeVoxels)
        in.fail(
            offsetof(FileHeader, activeVoxels),
            detail::concat("header says ", h.activeVoxels, " active voxels but the data holds ", vol->mActiveCount));
    return vol;
}

} // namespace vdbvox
