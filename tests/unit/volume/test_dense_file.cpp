// test_dense_file.cpp — the .vxd format: round trip, and every kind of damage
// rejected with a sentence naming the file and the byte.
#include "test_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

using namespace vdbvox;

namespace {

std::unique_ptr<DenseVolume> sampleVolume()
{
    auto v = std::make_unique<DenseVolume>(CoordBBox(Coord(-3, 0, 2), Coord(4, 5, 9)),
                                           Transform(0.125, DVec3(1.0, -2.0, 0.5)));
    for (int i = 0; i < 40; ++i)
        v->setVoxel(Coord(-3 + i % 8, (i * 5) % 6, 2 + (i * 3) % 8),
                    Rgba8(uint8_t(i * 6), 100, uint8_t(255 - i), uint8_t(1 + i)));
    return v;
}

std::vector<char> readAll(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void writeAll(const std::string& path, const std::vector<char>& bytes)
{
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

/// Loads `path` and returns the error message (fails the test if it loads).
std::string loadError(const std::string& path)
{
    try {
        DenseVolume::load(path);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << path << " loaded although it is damaged";
    return {};
}

} // namespace

TEST(DenseFile, RoundTripIsBitExact)
{
    test::TempDir dir;
    const auto v = sampleVolume();
    const std::string path = dir.file("a.vxd");
    v->save(path);
    EXPECT_TRUE(DenseVolume::isDenseFile(path));
    const auto w = DenseVolume::load(path);
    EXPECT_EQ(w->extent(), v->extent());
    EXPECT_EQ(w->transform(), v->transform());
    EXPECT_EQ(w->activeVoxelCount(), v->activeVoxelCount());
    EXPECT_EQ(w->bounds(), v->bounds());
    v->forEachActive([&](const Coord& c, Rgba8 value) { EXPECT_EQ(w->getVoxel(c), value); });
    // Saving the loaded volume again gives the same bytes.
    const std::string again = dir.file("b.vxd");
    w->save(again);
    EXPECT_EQ(readAll(path), readAll(again));
}

TEST(DenseFile, MappedAndReadLoadsAreTheSameVolumeAndEditsCopy)
{
    test::TempDir dir;
    const auto v = sampleVolume();
    const std::string path = dir.file("a.vxd");
    v->save(path);
    const auto mapped = DenseVolume::load(path, MappedFile::Mode::Map);
    const auto read = DenseVolume::load(path, MappedFile::Mode::Read);
    // (Where the platform cannot map, Map reads too; Linux maps.)
#if defined(__linux__)
    EXPECT_TRUE(mapped->isMapped() || std::getenv("VDBVOX_MMAP") != nullptr);
#endif
    EXPECT_FALSE(read->isMapped());
    EXPECT_EQ(mapped->activeVoxelCount(), read->activeVoxelCount());
    EXPECT_EQ(mapped->bounds(), read->bounds());
    const std::string a = dir.file("m.vxd"), b = dir.file("r.vxd");
    mapped->save(a);
    read->save(b);
    EXPECT_EQ(readAll(a), readAll(b));
    // An edit copies the voxels out of the mapping: the file stays as it was.
    const std::vector<char> before = readAll(path);
    mapped->setVoxel(Coord(0, 0, 2), Rgba8(1, 2, 3, 255));
    EXPECT_FALSE(mapped->isMapped());
    EXPECT_EQ(mapped->getVoxel(Coord(0, 0, 2)), Rgba8(1, 2, 3, 255));
    EXPECT_EQ(readAll(path), before);
    EXPECT_EQ(read->getVoxel(Coord(0, 0, 2)), v->getVoxel(Coord(0, 0, 2)));
    // Saving over the mapped file itself (temp file + rename) keeps the data.
    const auto again = DenseVolume::load(path);
    again->save(path);
    EXPECT_EQ(readAll(path), before);
}

TEST(DenseFile, TruncatedFilesRejected)
{
    test::TempDir dir;
    const std::string path = dir.file("a.vxd");
    sampleVolume()->save(path);
    const auto bytes = readAll(path);
    for (size_t keep : {size_t(0), size_t(7), size_t(50), size_t(103), size_t(104), bytes.size() - 1}) {
        const std::string cut = dir.file("cut.vxd");
        writeAll(cut, std::vector<char>(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep)));
        const std::string msg = loadError(cut);
        EXPECT_NE(msg.find("cut.vxd"), std::string::npos) << msg;
        EXPECT_TRUE(msg.find("truncated") != std::string::npos || msg.find("wrong magic") != std::string::npos)
            << "keep=" << keep << ": " << msg;
    }
}

TEST(DenseFile, CorruptionRejectedWithReason)
{
    test::TempDir dir;
    const std::string path = dir.file("a.vxd");
    sampleVolume()->save(path);
    const auto good = readAll(path);
    struct Damage {
        size_t offset;
        const char* expect;
    };
    const Damage cases[] = {
        {0, "wrong magic"},      // magic
        {8, "version"},          // version field
        {12, "byte order"},      // endianness mark
        {40, "header checksum"}, // a dimension byte
        {good.size() - 3, "voxel data checksum"},
    };
    for (const Damage& d : cases) {
        auto bytes = good;
        bytes[d.offset] = char(bytes[d.offset] ^ 0x5a);
        const std::string bad = dir.file("bad.vxd");
        writeAll(bad, bytes);
        const std::string msg = loadError(bad);
        EXPECT_NE(msg.find(d.expect), std::string::npos) << "offset " << d.offset << ": " << msg;
        EXPECT_NE(msg.find("byte "), std::string::npos) << msg;
    }
}

TEST(DenseFile, HugeDimensionsInAConsistentHeaderDoNotAllocate)
{
    // A hostile header with valid checksum claiming 2^30 voxels per axis must be
    // refused by the size check before any allocation.
    test::TempDir dir;
    const std::string path = dir.file("a.vxd");
    sampleVolume()->save(path);
    auto bytes = readAll(path);
    const uint32_t huge = 1u << 30;
    for (int a = 0; a < 3; ++a) std::memcpy(bytes.data() + 36 + 4 * a, &huge, 4);
    const uint64_t sum = checksum64(bytes.data(), 96);
    std::memcpy(bytes.data() + 96, &sum, 8);
    writeAll(path, bytes);
    const std::string msg = loadError(path);
    EXPECT_NE(msg.find("need"), std::string::npos) << msg;
}

TEST(DenseFile, NotADenseFile)
{
    test::TempDir dir;
    const std::string path = dir.file("mesh.vxd");
    std::ofstream(path) << "ply\nformat ascii 1.0\n";
    EXPECT_FALSE(DenseVolume::isDenseFile(path));
    EXPECT_NE(loadError(path).find("truncated"), std::string::npos);
}
