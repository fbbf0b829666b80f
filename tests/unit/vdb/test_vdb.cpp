// test_vdb.cpp — the OpenVDB backend: files other tools read, the NanoVDB
// file, and its statistics.
#include "test_util.h"
#include "unit/vdb/vdb_fixtures.h"

#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/vdb/vdb_volume.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>

using namespace vdbvox;

// Our .vdb holds float density and Vec3s Cd, and reads back to the exact
// 8-bit colours (pyopenvdb reads the same file: tests/clients).
TEST(Vdb, SavedFileRoundTripsThroughDensityAndCd)
{
    test::TempDir dir;
    auto v = test::sampleVdbVolume();
    v->setVoxel(Coord(5, 6, 7), Rgba8(255, 1, 128, 255));
    v->setVoxel(Coord(6, 6, 7), Rgba8(0, 0, 0, 1));
    const std::string path = dir.file("t.vdb");
    v->save(path);
    EXPECT_TRUE(VdbVolume::isVdbFile(path));
    const auto back = VdbVolume::load(path);
    ASSERT_EQ(back->activeVoxelCount(), v->activeVoxelCount());
    EXPECT_EQ(back->extent(), v->extent());
    EXPECT_EQ(back->transform(), v->transform());
    v->forEachActive([&](const Coord& c, Rgba8 value) { ASSERT_EQ(back->getVoxel(c), value) << c.x << "," << c.y; });
    // The grids by name: a fog volume (any client) and its colour.
    VdbImportOptions cd;
    cd.gridName = "Cd";
    EXPECT_NE(test::errorOf([&] { VdbVolume::load(path, cd); }).find("vec3s"), std::string::npos)
        << "Cd is a Vec3s grid (not voxels by itself)";
}

// A voxel size and origin that are not binary fractions come back bit for
// bit from .vdb (the map's matrix for the size, our metadata for the origin),
// and the size exactly from .nvdb (its map holds the matrix in doubles; the
// origin there is the centre of voxel 0 less half a voxel, within an ulp).
// OpenVDB's Transform::voxelSize() measured 2/48 one ulp short, which moved
// a render's silhouette.
TEST(Vdb, TransformRoundTripsBitForBit)
{
    test::TempDir dir;
    const Transform xform(2.0 / 48, DVec3(-1.0 / 3, 0.1, -7.3));
    VdbVolume v(CoordBBox::fromDim(8, 8, 8), xform);
    v.setVoxel(Coord(1, 2, 3), Rgba8(10, 20, 30, 255));
    v.save(dir.file("t.vdb"));
    const auto back = VdbVolume::load(dir.file("t.vdb"));
    EXPECT_EQ(back->transform().voxelSize(), xform.voxelSize());
    EXPECT_EQ(back->transform().origin(), xform.origin());
    v.saveNanoVdb(dir.file("t.nvdb"));
    const auto nano = BackendRegistry::global().open(dir.file("t.nvdb"));
    EXPECT_EQ(nano->transform().voxelSize(), xform.voxelSize());
    for (int axis = 0; axis < 3; ++axis)
        EXPECT_NEAR(nano->transform().origin()[axis], xform.origin()[axis],
                    2 * std::numeric_limits<double>::epsilon() * std::abs(xform.origin()[axis]))
            << "axis " << axis;
}

TEST(Vdb, VdbPrintReadsOurFiles)
{
    if (std::system("command -v vdb_print > /dev/null 2>&1") != 0) GTEST_SKIP() << "vdb_print not installed";
    test::TempDir dir;
    test::sampleVdbVolume()->save(dir.file("t.vdb"));
    const std::string out = dir.file("print.txt");
    ASSERT_EQ(std::system(("vdb_print \"" + dir.file("t.vdb") + "\" > \"" + out + "\" 2>&1").c_str()), 0);
    std::ifstream in(out);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NE(text.find("density"), std::string::npos) << text;
    EXPECT_NE(text.find("float"), std::string::npos) << text;
    EXPECT_NE(text.find("Cd"), std::string::npos) << text;
    EXPECT_NE(text.find("vec3s"), std::string::npos) << text;
    EXPECT_EQ(text.find("int32"), std::string::npos) << "no int32 grid, which pyopenvdb cannot read: " << text;
}

TEST(Vdb, NanoVdbFileIsWrittenAtomically)
{
    test::TempDir dir;
    const auto v = test::sampleVdbVolume();
    v->saveNanoVdb(dir.file("t.nvdb"));
    std::ifstream in(dir.file("t.nvdb"), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    EXPECT_GE(bytes.size(), v->nanoVdbBytes());
    EXPECT_EQ(dir.entryCount(), 1u);
    EXPECT_THROW(v->saveNanoVdb(dir.file("missing/t.nvdb")), Error);
}

TEST(Vdb, NanoVdbFileReadsBackTheSameVoxelsAndRefusesDamage)
{
    test::TempDir dir;
    const auto v = test::sampleVdbVolume();
    v->saveNanoVdb(dir.file("t.nvdb"));
    const auto back = BackendRegistry::global().open(dir.file("t.nvdb"));
    ASSERT_EQ(back->activeVoxelCount(), v->activeVoxelCount());
    EXPECT_EQ(back->transform(), v->transform());
    size_t mismatches = 0;
    v->forEachActive([&](const Coord& c, Rgba8 value) { mismatches += back->getVoxel(c) == value ? 0 : 1; });
    EXPECT_EQ(mismatches, 0u);

    std::ifstream in(dir.file("t.nvdb"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    {
        std::string flipped = bytes;
        flipped[flipped.size() / 2] = char(flipped[flipped.size() / 2] ^ 0x5a);
        std::ofstream(dir.file("flipped.nvdb"), std::ios::binary) << flipped;
    }
    std::ofstream(dir.file("short.nvdb"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
    EXPECT_NE(test::openError(dir.file("flipped.nvdb")).find("fails validation"), std::string::npos);
    EXPECT_NE(test::openError(dir.file("short.nvdb")).find("short.nvdb: cannot read the .nvdb"), std::string::npos);
}

TEST(Vdb, StatisticsReportBothStructures)
{
    const auto v = test::sampleVdbVolume();
    const Statistics s = v->statistics();
    ASSERT_NE(s.find("openvdb_memory_bytes"), nullptr);
    ASSERT_NE(s.find("nanovdb_bytes"), nullptr);
    EXPECT_GT(std::get<int64_t>(*s.find("nanovdb_bytes")), int64_t(v->activeVoxelCount()) * 4);
    const auto counts = v->nodeCounts();
    ASSERT_EQ(counts.size(), 4u); // leaf, lower, upper, root
    EXPECT_GT(counts[0], counts[1]);
}
