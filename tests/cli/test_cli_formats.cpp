// test_cli_formats.cpp — the files convert writes are the sizes users asked
// for and read the way other tools read them: --res N is N voxels, binvox and
// vox carry the volume's own extent (never the octree's power-of-two cube),
// large volumes become MagicaVoxel scenes, and `info --json` is data.
#include "cli/cli_runner.h"
#include "test_util.h"

#include "vdbvox/image/image.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

using vdbvox::test::infoJson;
using vdbvox::test::RunResult;
using vdbvox::test::runTool;
using vdbvox::test::writeSphereObj;

namespace {

/// The "dim" line of a .binvox header, as binvox readers see it.
std::string binvoxDims(const std::string& path)
{
    std::istringstream in(vdbvox::test::readFile(path));
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("dim ", 0) == 0) return line.substr(4);
    return "";
}

/// Every SIZE chunk of a .vox file (x, y, z as MagicaVoxel stores them).
std::vector<std::array<int32_t, 3>> voxModelSizes(const std::string& path)
{
    const std::string b = vdbvox::test::readFile(path);
    std::vector<std::array<int32_t, 3>> sizes;
    for (size_t at = 20; at + 12 <= b.size();) { // after "VOX ", version, the MAIN header
        int32_t n = 0, m = 0;
        std::memcpy(&n, b.data() + at + 4, 4);
        std::memcpy(&m, b.data() + at + 8, 4);
        if (b.compare(at, 4, "SIZE") == 0) {
            std::array<int32_t, 3> s{};
            std::memcpy(s.data(), b.data() + at + 12, 12);
            sizes.push_back(s);
        }
        at += 12 + size_t(n) + size_t(m);
    }
    return sizes;
}

} // namespace

// --res N is the grid: N voxels along the longest axis, the padding included,
// in every output; binvox is the N^3 cube binvox -d N writes.
TEST(CliFormats, ResolutionIsTheGridInEveryFormat)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    for (const int res : {32, 100, 128}) {
        const std::string n = std::to_string(res);
        ASSERT_EQ(runTool("convert ball.obj b.binvox --res " + n, dir).exitCode, 0);
        EXPECT_EQ(binvoxDims(dir.file("b.binvox")), n + " " + n + " " + n) << "--res " << res;
        ASSERT_EQ(runTool("convert ball.obj b.vox --res " + n, dir).exitCode, 0);
        const auto sizes = voxModelSizes(dir.file("b.vox"));
        ASSERT_EQ(sizes.size(), 1u);
        EXPECT_EQ(sizes[0], (std::array<int32_t, 3>{res, res, res})) << "--res " << res;
        for (const char* ext : {".mxo", ".vdb", ".vxd"}) {
            ASSERT_EQ(runTool("convert ball.obj b" + std::string(ext) + " --res " + n, dir).exitCode, 0);
            const auto info = infoJson("b" + std::string(ext), dir);
            EXPECT_EQ(info["dims"], nlohmann::json::array({res, res, res})) << ext << " --res " << res;
            // --padding 1 (the default): one empty voxel on every side.
            EXPECT_EQ(info["bounds_min"], nlohmann::json::array({1, 1, 1})) << ext << " --res " << res;
            EXPECT_EQ(info["bounds_max"], nlohmann::json::array({res - 2, res - 2, res - 2})) << ext;
        }
    }
    // The octree keeps the extent through its own file too, so a .mxo of 100^3
    // converts to a 100^3 binvox.
    ASSERT_EQ(runTool("convert ball.obj c.mxo --res 100 --padding 3", dir).exitCode, 0);
    EXPECT_EQ(infoJson("c.mxo", dir)["bounds_min"], nlohmann::json::array({3, 3, 3}));
    ASSERT_EQ(runTool("convert c.mxo c.binvox", dir).exitCode, 0);
    EXPECT_EQ(binvoxDims(dir.file("c.binvox")), "100 100 100");
}

// Beyond MagicaVoxel's 256 voxels per model the volume is a scene of 256^3
// models, and reading it back gives the same voxels.
TEST(CliFormats, LargeVolumesBecomeMagicaVoxelScenes)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    ASSERT_EQ(runTool("convert ball.obj big.mxo --res 300", dir).exitCode, 0);
    const RunResult w = runTool("convert big.mxo big.vox", dir);
    ASSERT_EQ(w.exitCode, 0) << w.output;
    EXPECT_EQ(voxModelSizes(dir.file("big.vox")).size(), 8u) << "2 x 2 x 2 models";
    ASSERT_EQ(runTool("convert big.vox back.mxo", dir).exitCode, 0);
    const auto a = infoJson("big.mxo", dir), b = infoJson("back.mxo", dir);
    EXPECT_EQ(a["active_voxels"], b["active_voxels"]);
    EXPECT_EQ(a["dims"], b["dims"]);
    EXPECT_EQ(a["bounds_min"], b["bounds_min"]);
    EXPECT_EQ(a["bounds_max"], b["bounds_max"]);
}

// info --json: numbers and lists of numbers, never text to parse.
TEST(CliFormats, InfoJsonIsDataForEveryFormat)
{
    vdbvox::test::TempDir dir;
    ASSERT_EQ(runTool("generate torus --res 32 -o t.mxo", dir).exitCode, 0);
    for (const char* out : {"t.vxd", "t.vdb", "t.nvdb", "t.binvox", "t.vox"})
        ASSERT_EQ(runTool(std::string("convert t.mxo ") + out, dir).exitCode, 0) << out;
    for (const char* file : {"t.mxo", "t.vxd", "t.vdb", "t.nvdb", "t.binvox", "t.vox"}) {
        const auto v = infoJson(file, dir);
        EXPECT_TRUE(v["active_voxels"].is_number_integer()) << file;
        EXPECT_TRUE(v["voxel_size"].is_number()) << file;
        for (const char* key : {"dims", "origin", "bounds_min", "bounds_max"}) {
            ASSERT_TRUE(v[key].is_array()) << file << " " << key << ": " << v.dump();
            ASSERT_EQ(v[key].size(), 3u) << file << " " << key;
            for (const auto& x : v[key]) EXPECT_TRUE(x.is_number()) << file << " " << key;
        }
    }
}

// A foreign fog keeps every voxel and its density range: its maximum
// intensity projection shows the smoke's structure, not a flat silhouette.
TEST(CliFormats, FogVolumesKeepTheirDensities)
{
    REQUIRE_SHARED(smoke, "vdb/cortex_smoke.vdb");
    vdbvox::test::TempDir dir;
    const RunResult info = runTool("info \"" + smoke + "\" --json", dir);
    ASSERT_EQ(info.exitCode, 0) << info.output;
    const auto v = nlohmann::json::parse(info.output)["volume"];
    EXPECT_EQ(v["active_voxels"], 1049275) << "every voxel of vdb_print's count";
    EXPECT_NE(v["import"].get<std::string>().find("largest density"), std::string::npos) << v.dump();
    const RunResult r = runTool("render \"" + smoke + "\" -o mip.exr --mode mip --size 160x120", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const vdbvox::Image img = vdbvox::Image::read(dir.file("mip.exr"));
    std::set<int> levels;
    for (const vdbvox::Vec4& p : img.pixels())
        if (p.w > 0.0f) levels.insert(int(std::lround(p.w * 255.0f)));
    EXPECT_GT(levels.size(), 100u) << "distinct opacities in the projection";
    // --density-scale is the user's choice, named in the note.
    const RunResult scaled = runTool("info \"" + smoke + "\" --json --density-scale 2", dir);
    EXPECT_NE(scaled.output.find("--density-scale"), std::string::npos) << scaled.output;
    EXPECT_EQ(runTool("info \"" + smoke + "\" --density-scale 0", dir).exitCode, 2);
}
