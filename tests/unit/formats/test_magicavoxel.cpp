// test_magicavoxel.cpp — MagicaVoxel .vox: the sample files load with their
// voxel counts (MANIFEST.md), scene-graph chunks are skipped, round trips keep
// voxels and colours, and broken chunks are refused with the byte.
#include "test_util.h"

#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/formats/magicavoxel.h"
#include "vdbvox/volume/registry.h"

#include <cstring>
#include <fstream>
#include <iterator>

using namespace vdbvox;

namespace {

/// A minimal version-150 file: one model of `size`, the given XYZI bytes, optional extra chunk.
std::string voxFile(int sx, int sy, int sz, const std::vector<uint8_t>& xyzi, const std::string& extra = "")
{
    std::string body;
    auto put32 = [&](std::string& s, int32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
    body += "SIZE";
    put32(body, 12);
    put32(body, 0);
    put32(body, sx);
    put32(body, sy);
    put32(body, sz);
    body += "XYZI";
    put32(body, int32_t(4 + xyzi.size()));
    put32(body, 0);
    put32(body, int32_t(xyzi.size() / 4));
    body.append(reinterpret_cast<const char*>(xyzi.data()), xyzi.size());
    body += extra;
    std::string f = "VOX ";
    put32(f, 150);
    f += "MAIN";
    put32(f, 0);
    put32(f, int32_t(body.size()));
    return f + body;
}

} // namespace

TEST(MagicaVoxel, SampleFilesLoadWithTheirVoxelCounts)
{
    if (test::sharedData("vox").empty()) GTEST_SKIP() << "../shared/data/vox is not present";
    // Counts from ../shared/data/MANIFEST.md (section 3b).
    const std::pair<const char*, uint64_t> expected[] = {
        {"vox/anim/T-Rex.vox", 10219}, // 8 models (PACK)
        {"vox/character/chr_bow.vox", 399},
        {"vox/monument/monu0.vox", 12717},
        {"vox/opengametools/test_groups.vox", 1754},                // 15 shapes placed by the scene graph's groups
        {"vox/opengametools/test_multiple_model_scene.vox", 12926}, // 43 shapes of 41 models
        {"vox/opengametools/test_meta_chunk.vox", 64000},           // version 200
        {"vox/scan/teapot.vox", 28411},
    };
    for (const auto& [rel, count] : expected) {
        const std::string path = test::sharedData(rel);
        ASSERT_FALSE(path.empty()) << rel;
        EXPECT_EQ(BackendRegistry::global().open(path)->activeVoxelCount(), count) << rel;
    }
}

TEST(MagicaVoxel, ZUpBecomesYUpAndPaletteAppliesIndexMinusOne)
{
    test::TempDir dir;
    std::string rgba = "RGBA";
    const int32_t n = 1024, zero = 0;
    rgba.append(reinterpret_cast<const char*>(&n), 4);
    rgba.append(reinterpret_cast<const char*>(&zero), 4);
    for (int i = 0; i < 256; ++i) {
        const uint8_t c[4] = {uint8_t(i), uint8_t(255 - i), 7, 255};
        rgba.append(reinterpret_cast<const char*>(c), 4);
    }
    // Voxel at vox (1, 0, 3) with colour index 5 -> palette entry 4.
    std::ofstream(dir.file("a.vox"), std::ios::binary) << voxFile(2, 2, 4, {1, 0, 3, 5}, rgba);
    const auto v = BackendRegistry::global().open(dir.file("a.vox"));
    ASSERT_EQ(v->activeVoxelCount(), 1u);
    EXPECT_EQ(v->getVoxel(Coord(1, 3, 1)), Rgba8(4, 251, 7, 255)); // (x, z, sizeY-1-y)
}

TEST(MagicaVoxel, DefaultPaletteWithoutRgba)
{
    EXPECT_EQ(magicaVoxelDefaultColour(1), Rgba8(255, 255, 255, 255));
    EXPECT_EQ(magicaVoxelDefaultColour(2), Rgba8(255, 255, 204, 255));
    EXPECT_EQ(magicaVoxelDefaultColour(215), Rgba8(0, 0, 51, 255));
    EXPECT_EQ(magicaVoxelDefaultColour(216), Rgba8(238, 0, 0, 255));
    EXPECT_EQ(magicaVoxelDefaultColour(255), Rgba8(17, 17, 17, 255));
    test::TempDir dir;
    std::ofstream(dir.file("d.vox"), std::ios::binary) << voxFile(1, 1, 1, {0, 0, 0, 2});
    EXPECT_EQ(BackendRegistry::global().open(dir.file("d.vox"))->getVoxel(Coord(0, 0, 0)), Rgba8(255, 255, 204, 255));
}

TEST(MagicaVoxel, RoundTripKeepsVoxelsAndColours)
{
    test::TempDir dir;
    DenseVolume v(CoordBBox::fromDim(10, 12, 14), Transform());
    for (int i = 0; i < 300; ++i)
        v.setVoxel(Coord(i % 10, (i * 7) % 12, (i * 3) % 14), Rgba8(uint8_t(i % 50 * 5), 10, 20, 255));
    const BackendEntry& vox = *BackendRegistry::global().byName("vox");
    saveAs(vox, v, dir.file("r.vox"));
    const auto w = BackendRegistry::global().open(dir.file("r.vox"));
    EXPECT_EQ(w->activeVoxelCount(), v.activeVoxelCount());
    v.forEachActive([&](const Coord& c, Rgba8 value) { ASSERT_EQ(w->getVoxel(c), value); });
}

TEST(MagicaVoxel, BrokenChunksAreRefusedWithTheByte)
{
    test::TempDir dir;
    std::ofstream(dir.file("outside.vox"), std::ios::binary) << voxFile(2, 2, 2, {0, 5, 0, 1});
    EXPECT_NE(test::openError(dir.file("outside.vox")).find("outside its model of 2x2x2"), std::string::npos);
    std::ofstream(dir.file("index0.vox"), std::ios::binary) << voxFile(2, 2, 2, {0, 0, 0, 0});
    EXPECT_NE(test::openError(dir.file("index0.vox")).find("palette index 0"), std::string::npos);
    std::string big = voxFile(2, 2, 2, {0, 0, 0, 1});
    const int32_t huge = 0x7fffff00;
    std::memcpy(&big[20 + 4], &huge, 4); // the SIZE chunk's content size
    std::ofstream(dir.file("big.vox"), std::ios::binary) << big;
    const std::string msg = test::openError(dir.file("big.vox"));
    EXPECT_NE(msg.find("more than the"), std::string::npos) << msg;
    EXPECT_NE(msg.find("byte 24"), std::string::npos) << msg;
    std::ofstream(dir.file("cut.vox"), std::ios::binary) << voxFile(2, 2, 2, {0, 0, 0, 1}).substr(0, 30);
    EXPECT_NE(test::openError(dir.file("cut.vox")).find("cut.vox"), std::string::npos);
}

// Beyond 256 voxels in an axis a volume becomes a scene of 256^3 models,
// placed by the scene graph: reading it back assembles the same voxels.
TEST(MagicaVoxel, LargeVolumesRoundTripAsASceneOfModels)
{
    test::TempDir dir;
    DenseVolume large(CoordBBox::fromDim(600, 300, 200), Transform());
    std::mt19937 rng(8);
    std::uniform_int_distribution<int> x(0, 599), y(0, 299), z(0, 199), c(0, 5);
    const Rgba8 colours[] = {{255, 0, 0, 255}, {0, 255, 0, 255},    {0, 0, 255, 255},
                             {9, 9, 9, 255},   {200, 100, 50, 255}, {1, 2, 3, 255}};
    for (int i = 0; i < 20000; ++i) large.setVoxel(Coord(x(rng), y(rng), z(rng)), colours[c(rng)]);
    // The corners, so the tiles at every edge hold something.
    large.setVoxel(Coord(0, 0, 0), colours[0]);
    large.setVoxel(Coord(599, 299, 199), colours[1]);
    saveAs(*BackendRegistry::global().byName("vox"), large, dir.file("large.vox"));
    const auto back = BackendRegistry::global().open(dir.file("large.vox"));
    EXPECT_EQ(back->extent(), large.extent());
    ASSERT_EQ(back->activeVoxelCount(), large.activeVoxelCount());
    large.forEachActive(
        [&](const Coord& p, Rgba8 v) { ASSERT_EQ(back->getVoxel(p), v) << p.x << "," << p.y << "," << p.z; });
    // 3 x 1 x 2 models (MagicaVoxel's z is our y) and the scene graph placing them.
    const std::string bytes = test::readFile(dir.file("large.vox"));
    size_t models = 0;
    for (size_t at = bytes.find("SIZE"); at != std::string::npos; at = bytes.find("SIZE", at + 4)) ++models;
    EXPECT_EQ(models, 6u);
    EXPECT_NE(bytes.find("nGRP"), std::string::npos);
    EXPECT_NE(bytes.find("nSHP"), std::string::npos);
}
