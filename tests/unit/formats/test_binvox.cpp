// test_binvox.cpp — .binvox exactly per its format: the sample files load with
// the voxel counts their runs imply, round trips keep every voxel, and broken
// files are refused with the line or byte.
#include "test_util.h"

#include "vdbvox/formats/binvox.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"

#include <fstream>
#include <iterator>

using namespace vdbvox;

namespace {

/// Occupied voxels a binvox file's runs declare, counted straight from the bytes.
uint64_t occupiedFromRuns(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const size_t data = bytes.find("\ndata\n") + 6;
    uint64_t n = 0;
    for (size_t i = data; i + 1 < bytes.size(); i += 2)
        if (bytes[i] == 1) n += uint8_t(bytes[i + 1]);
    return n;
}

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

} // namespace

TEST(Binvox, SampleFilesLoadWithTheirRunCounts)
{
    const std::string dir = test::sharedData("binvox");
    if (dir.empty()) GTEST_SKIP() << "../shared/data/binvox is not present";
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".binvox") continue;
        const auto v = BackendRegistry::global().open(e.path().string());
        EXPECT_EQ(v->activeVoxelCount(), occupiedFromRuns(e.path().string())) << e.path();
        EXPECT_EQ(v->extent(), CoordBBox::fromDim(32, 32, 32)) << e.path();
        ++files;
    }
    EXPECT_GE(files, 10);
}

TEST(Binvox, RoundTripKeepsVoxelsAndPlacement)
{
    const std::string src = test::sharedData("binvox/binvoxrw_8a85.binvox");
    if (src.empty()) GTEST_SKIP() << "sample not present";
    test::TempDir dir;
    const auto a = BackendRegistry::global().open(src);
    const BackendEntry& binvox = *BackendRegistry::global().byName("binvox");
    saveAs(binvox, *a, dir.file("copy.binvox"));
    const auto b = BackendRegistry::global().open(dir.file("copy.binvox"));
    EXPECT_EQ(b->activeVoxelCount(), a->activeVoxelCount());
    a->forEachActive([&](const Coord& c, Rgba8) { ASSERT_FALSE(b->getVoxel(c).isEmpty()); });
    EXPECT_NEAR(b->transform().voxelSize(), 30.206 / 32, 1e-12);
    EXPECT_NEAR(b->transform().origin().x, 1131.81, 1e-9);
    EXPECT_EQ(occupiedFromRuns(dir.file("copy.binvox")), a->activeVoxelCount());
}

TEST(Binvox, OrderIsYFastestThenZThenX)
{
    test::TempDir dir;
    // dim 2: voxel index 1 is (x0,y1,z0); index 2 is (x0,y0,z1); index 4 is (x1,y0,z0).
    std::string f = "#binvox 1\ndim 2 2 2\ntranslate 0 0 0\nscale 1\ndata\n";
    f += std::string("\x00\x01\x01\x02\x00\x01\x01\x01\x00\x03", 10); // 0 | 1 1 | 0 | 1 | 0 0 0
    writeBytes(dir.file("o.binvox"), f);
    const auto v = BackendRegistry::global().open(dir.file("o.binvox"));
    EXPECT_EQ(v->activeVoxelCount(), 3u);
    EXPECT_FALSE(v->getVoxel(Coord(0, 1, 0)).isEmpty());
    EXPECT_FALSE(v->getVoxel(Coord(0, 0, 1)).isEmpty());
    EXPECT_FALSE(v->getVoxel(Coord(1, 0, 0)).isEmpty());
    EXPECT_TRUE(v->getVoxel(Coord(0, 0, 0)).isEmpty());
}

TEST(Binvox, BrokenFilesAreRefusedWithWhere)
{
    test::TempDir dir;
    const std::string head = "#binvox 1\ndim 2 2 2\ntranslate 0 0 0\nscale 1\ndata\n";
    writeBytes(dir.file("short.binvox"), head + std::string("\x01\x05", 2));
    EXPECT_NE(test::openError(dir.file("short.binvox")).find("runs cover 5 of the 8 voxels"), std::string::npos);
    writeBytes(dir.file("long.binvox"), head + std::string("\x01\x09", 2));
    EXPECT_NE(test::openError(dir.file("long.binvox")).find("more than the 8 voxels"), std::string::npos);
    writeBytes(dir.file("value.binvox"), head + std::string("\x07\x08", 2));
    EXPECT_NE(test::openError(dir.file("value.binvox")).find("run value 7"), std::string::npos);
    writeBytes(dir.file("zero.binvox"), head + std::string("\x01\x00", 2));
    EXPECT_NE(test::openError(dir.file("zero.binvox")).find("run count 0"), std::string::npos);
    writeBytes(dir.file("huge.binvox"), "#binvox 1\ndim 100000 100000 100000\ndata\n");
    EXPECT_NE(test::openError(dir.file("huge.binvox")).find("huge.binvox:2: dim 100000"), std::string::npos);
    writeBytes(dir.file("odd.binvox"), "#binvox 1\nwhat is this\ndata\n");
    EXPECT_NE(test::openError(dir.file("odd.binvox")).find("odd.binvox:2: unknown header line"), std::string::npos);
    writeBytes(dir.file("cube.binvox"), "#binvox 1\ndim 2 3 2\ndata\n");
    EXPECT_NE(test::openError(dir.file("cube.binvox")).find("not a cube"), std::string::npos);
}
