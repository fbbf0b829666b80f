// test_cli.cpp — the vdbvox executable end to end, one workflow per test:
// generate, convert, info, render, compare, animate, demo and the image plugin.
// Runs the real binary (VDBVOX_EXE); bad input and lost-data checks are in
// test_cli_bad_input.cpp and test_cli_no_lost_data.cpp.
#include "cli/cli_runner.h"
#include "render_lanes.h"
#include "test_util.h"

#include "vdbvox/base/system.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh_io.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

using vdbvox::test::RunResult;
using vdbvox::test::runTool;

TEST(Cli, HelpForEveryCommandSucceeds)
{
    vdbvox::test::TempDir dir;
    for (const char* cmd : {"--help", "generate --help", "render --help", "info --help", "demo --help",
                            "animate --help", "convert --help", "compare --help"}) {
        const RunResult r = runTool(cmd, dir);
        EXPECT_EQ(r.exitCode, 0) << cmd << "\n" << r.output;
        EXPECT_NE(r.output.find("Usage"), std::string::npos) << r.output;
    }
    const RunResult gen = runTool("generate --help", dir);
    EXPECT_NE(gen.output.find("major="), std::string::npos) << "shape parameters are documented";
}

TEST(Cli, GenerateInfoRenderPipelineWritesStatistics)
{
    vdbvox::test::TempDir dir;
    RunResult r = runTool("generate torus --res 48 -o t.vxd --stats-json gen.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = runTool("info t.vxd --json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto info = nlohmann::json::parse(r.output);
    const int64_t voxels = info["volume"]["active_voxels"].get<int64_t>();
    EXPECT_GT(voxels, 1000);

    r = runTool("render t.vxd -o t.png --size 64x48 --shadows --threads 2 --stats-json render.json --heatmap h.png",
                dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(std::filesystem::exists(dir.file("t.png")));
    EXPECT_TRUE(std::filesystem::exists(dir.file("h.png")));
    std::ifstream in(dir.file("render.json"));
    const auto stats = nlohmann::json::parse(in);
    EXPECT_EQ(stats["volume"]["active_voxels"].get<int64_t>(), voxels);
    EXPECT_EQ(stats["render"]["rays"].get<int64_t>(), 64 * 48);
    EXPECT_EQ(stats["render"]["threads"].get<int64_t>(), 2);
    EXPECT_GT(stats["render"]["rays_per_second"].get<double>(), 0.0);
    EXPECT_GT(stats["volume"]["memory_bytes"].get<int64_t>(), 48 * 48 * 48 * 3);
    for (const char* stage : {"load_ms", "render_ms", "write_ms"})
        EXPECT_TRUE(stats["stages"].contains(stage)) << stage;

    r = runTool("render t.vxd -o o.png --size 32x24 --orbit 90 --ortho 2 --normals gradient --stats-json o.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream oin(dir.file("o.json"));
    const auto o = nlohmann::json::parse(oin);
    EXPECT_EQ(o["render"]["orbit_deg"].get<double>(), 90.0);
    EXPECT_EQ(o["render"]["projection"], "orthographic");
}

TEST(Cli, OctreeBackendFromExtensionConversionAndLod)
{
    vdbvox::test::TempDir dir;
    RunResult r = runTool("generate sphere --res 48 -o s.mxo", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    // The octree's 64^3 cube is its own business: the volume is 48^3.
    EXPECT_EQ(r.output.find("rounded up"), std::string::npos) << r.output;
    r = runTool("info s.mxo --json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto info = nlohmann::json::parse(r.output);
    EXPECT_EQ(info["volume"]["backend"], "octree");
    EXPECT_EQ(info["volume"]["depth"], 6);
    r = runTool("generate sphere --res 48 -o s.vxd", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    // The same sphere, dense, rendered through the octree backend and at a coarse LOD.
    r = runTool("render s.vxd -o full.png --backend octree --size 48x32 --stats-json full.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = runTool("render s.mxo -o coarse.png --lod 2 --size 48x32 --stats-json coarse.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream full(dir.file("full.json")), coarse(dir.file("coarse.json"));
    const auto f = nlohmann::json::parse(full), c = nlohmann::json::parse(coarse);
    EXPECT_EQ(f["volume"]["active_voxels"], info["volume"]["active_voxels"]) << "conversion keeps every voxel";
    EXPECT_EQ(c["render"]["lod_depth"], 2);
    EXPECT_LT(c["render"]["mean_steps_per_ray"].get<double>(), f["render"]["mean_steps_per_ray"].get<double>());
}

// --simd: the same picture whichever way first-hit rays are walked, the way
// taken named in the statistics, and a wrong name refused.
TEST(Cli, SimdPacketsAndSingleRaysWriteTheSameImage)
{
    vdbvox::test::TempDir dir;
    RunResult r = runTool("generate torus --res 64 -o t.mxo", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string base = "render t.mxo --size 90x61 --shadows";
    std::vector<std::string> ways = {"off"};
    for (const std::string& copy : vdbvox::test::laneCopyNamesOfThisCpu()) ways.push_back(copy);
    for (const std::string& way : ways) {
        r = runTool(base + " -o " + way + ".png --simd " + way + " --stats-json " + way + ".json", dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
    }
    auto traversal = [&](const std::string& way) {
        std::ifstream in(dir.file(way + ".json"));
        return nlohmann::json::parse(in)["render"]["traversal"].get<std::string>();
    };
    EXPECT_EQ(traversal("off"), "single rays");
    EXPECT_EQ(traversal("sse4"), "packets of 4, sse4");
    const std::string off = vdbvox::test::readFile(dir.file("off.png"));
    ASSERT_FALSE(off.empty());
    for (const std::string& way : ways) EXPECT_EQ(vdbvox::test::readFile(dir.file(way + ".png")), off) << way;
    if (vdbvox::cpuHasAvx2()) {
        EXPECT_EQ(traversal("avx2"), "packets of 8, avx2");
    }
    if (vdbvox::cpuHasAvx512()) {
        EXPECT_EQ(traversal("avx512"), "packets of 16, avx512");
    } else {
        // A copy the CPU cannot run is refused with the CPU named, never taken.
        r = runTool(base + " -o x.png --simd avx512", dir);
        EXPECT_EQ(r.exitCode, 2) << r.output;
        EXPECT_NE(r.output.find("lacks AVX-512"), std::string::npos) << r.output;
    }
    // The default takes the widest lanes the CPU has (AVX-512, AVX2), else the single rays.
    r = runTool(base + " -o auto.png --stats-json auto.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(traversal("auto"), vdbvox::cpuHasAvx512() ? "packets of 16, avx512"
                                 : vdbvox::cpuHasAvx2() ? "packets of 8, avx2"
                                                        : "single rays");
    r = runTool(base + " -o x.png --simd avx1024", dir);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("unknown ray SIMD 'avx1024' (known: auto, off, sse4, avx2, avx512)"), std::string::npos)
        << r.output;
}

TEST(Cli, LodAutoCoarsensOnlyWhereCellsStayWithinAPixel)
{
    vdbvox::test::TempDir dir;
    RunResult r = runTool("generate sphere --res 128 -o s.mxo", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    auto render = [&](const std::string& size, const std::string& name) {
        const RunResult run = runTool(
            "render s.mxo -o " + name + ".png --lod auto --size " + size + " --stats-json " + name + ".json", dir);
        EXPECT_EQ(run.exitCode, 0) << run.output;
        std::ifstream in(dir.file(name + ".json"));
        return nlohmann::json::parse(in);
    };
    // A small image of a framed 128^3 sphere: a voxel is well under a pixel,
    // so auto renders a coarser depth of the 7-level tree.
    const auto small = render("32x24", "small");
    ASSERT_TRUE(small["render"].contains("lod_depth")) << small.dump();
    EXPECT_LT(small["render"]["lod_depth"].get<int>(), 7);
    EXPECT_GT(small["render"]["lod_depth"].get<int>(), 3) << "cells stay within a pixel, not much coarser";
    // A large one: a voxel covers more than a pixel, so full detail.
    const auto large = render("800x600", "large");
    EXPECT_FALSE(large["render"].contains("lod_depth")) << large.dump();
    EXPECT_NE(large["render"]["lod"].get<std::string>().find("depth 7 of 7"), std::string::npos) << large.dump();
}

TEST(Cli, StreamedSurfaceConversionWritesTheSameFile)
{
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    vdbvox::test::TempDir dir;
    RunResult r = runTool("convert " + bunny + " one.mxo --res 200", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = runTool("convert " + bunny + " slabs.mxo --res 200 --stream --stats-json s.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream a(dir.file("one.mxo"), std::ios::binary), b(dir.file("slabs.mxo"), std::ios::binary);
    const std::string one((std::istreambuf_iterator<char>(a)), {}), slabs((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(one.empty());
    EXPECT_TRUE(one == slabs) << "the streamed path builds the same tree";
    std::ifstream js(dir.file("s.json"));
    EXPECT_TRUE(nlohmann::json::parse(js)["stages"].contains("streamed"));
    // With stored normals too: the cubes' normals gather into the same field.
    for (const char* flags : {"one.mxo --res 200 --store-normals", "chunks.mxo --res 200 --store-normals --stream"}) {
        r = runTool("convert " + bunny + " " + flags, dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
    }
    EXPECT_EQ(vdbvox::test::readFile(dir.file("one.mxo")), vdbvox::test::readFile(dir.file("chunks.mxo")));
    EXPECT_NE(vdbvox::test::readFile(dir.file("one.mxo")), slabs) << "the normals are in the file";
}

TEST(Cli, StreamedSolidsAreTheOnePassSolids)
{
    // A solid reaches its backend as runs, box by box: cubes into the octree
    // and the DAG, slabs of x into the dense array and OpenVDB.  Both open
    // (winding) and closed (parity) inputs; the files must be the same.
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    vdbvox::test::TempDir dir;
    vdbvox::test::writeBoxObj(dir.file("box.obj"), vdbvox::DVec3(0.3), vdbvox::DVec3(7.9));
    for (const std::string& mesh : {bunny, dir.file("box.obj")})
        for (const char* ext : {".mxo", ".svdag", ".vxd"}) {
            const std::string one = dir.file(std::string("one") + ext), boxed = dir.file(std::string("boxed") + ext);
            RunResult r = runTool("convert " + mesh + " " + one + " --res 96 --solid", dir);
            ASSERT_EQ(r.exitCode, 0) << r.output;
            r = runTool("convert " + mesh + " " + boxed + " --res 96 --solid --stream --stats-json s.json", dir);
            ASSERT_EQ(r.exitCode, 0) << r.output;
            EXPECT_EQ(vdbvox::test::readFile(one), vdbvox::test::readFile(boxed)) << mesh << " into " << ext;
            std::ifstream js(dir.file("s.json"));
            const auto stats = nlohmann::json::parse(js);
            EXPECT_NE(stats["stages"]["streamed"].get<std::string>().find("solid runs"), std::string::npos);
            EXPECT_GT(stats["stages"]["solid_runs"].get<double>(), 0.0);
        }
}

// Under AddressSanitizer the shadow memory and quarantine are not the tool's peak.
#if defined(__SANITIZE_ADDRESS__)
#define VDBVOX_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VDBVOX_UNDER_ASAN 1
#endif
#endif

/// Converts with `args` (writing OUT and s.json in `dir`) and checks issue
/// 23's bound on the process's peak RSS: 2x the file + 256 MB.  Returns the
/// run's stages for further checks.
static nlohmann::json expectPeakWithinTwiceTheFile(const vdbvox::test::TempDir& dir, const std::string& args,
                                                   const std::string& out, double minFileBytes)
{
    const RunResult r = runTool(args + " --stats-json s.json", dir);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    std::ifstream js(dir.file("s.json"));
    const auto stats = nlohmann::json::parse(js);
    const double peak = stats["machine"]["peak_rss_bytes"].get<double>();
    std::ifstream f(dir.file(out), std::ios::binary | std::ios::ate);
    const double file = double(f.tellg());
    EXPECT_GT(file, minFileBytes);
    EXPECT_LT(peak, 2.0 * file + 256.0 * 1024 * 1024)
        << "peak " << peak / 1e6 << " MB for a " << file / 1e6 << " MB file";
    return stats["stages"];
}

TEST(Cli, PeakMemoryOfAStreamed2048ConversionStaysNearItsOutput)
{
#ifdef VDBVOX_UNDER_ASAN
    GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine are not the tool's peak";
#endif
    // Measured on the reference machine: ~296 MB for a 91 MB file (bound
    // 438 MB) built chunk by chunk; the one pass peaks at ~480 MB (730 MB
    // before its records were freed ahead of the build), slabs into the
    // octree at ~500 MB.
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    vdbvox::test::TempDir dir;
    const auto stages =
        expectPeakWithinTwiceTheFile(dir, "convert " + bunny + " b.mxo --res 2048 --threads 2 --stream", "b.mxo", 50e6);
    EXPECT_NE(stages["streamed"].get<std::string>().find("octree chunks"), std::string::npos);
}

TEST(Cli, PeakMemoryOfASolidFollowsItsOutputNotItsVolume)
{
#ifdef VDBVOX_UNDER_ASAN
    GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine are not the tool's peak";
#endif
    // The 1024^3 solid bunny: 213 M voxels in a ~14 MB tree.  As one list of
    // voxels it peaked at 6.75 GB; as runs, cube by cube (whole cubes inside
    // as one cell), at ~225 MB on the reference machine.
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    vdbvox::test::TempDir dir;
    const auto stages =
        expectPeakWithinTwiceTheFile(dir, "convert " + bunny + " s.mxo --res 1024 --solid --threads 2", "s.mxo", 5e6);
    EXPECT_NE(stages["streamed"].get<std::string>().find("solid runs"), std::string::npos);
}

TEST(Cli, ConvertBetweenEveryBackendKeepsTheVoxels)
{
    vdbvox::test::TempDir dir;
    ASSERT_EQ(runTool("generate torus --res 40 -o t.vxd", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert t.vxd t.vdb", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert t.vdb t.mxo", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert t.mxo back.vxd", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert t.vxd t.binvox", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert t.binvox fromBinvox.vdb", dir).exitCode, 0);
    const RunResult nano = runTool("convert t.mxo t.nvdb", dir);
    ASSERT_EQ(nano.exitCode, 0) << nano.output;
    EXPECT_TRUE(std::filesystem::exists(dir.file("t.nvdb")));
    auto voxels = [&](const char* file) {
        const RunResult r = runTool(std::string("info ") + file + " --json", dir);
        EXPECT_EQ(r.exitCode, 0) << r.output;
        return nlohmann::json::parse(r.output)["volume"]["active_voxels"].get<int64_t>();
    };
    const int64_t n = voxels("t.vxd");
    EXPECT_GT(n, 1000);
    EXPECT_EQ(voxels("t.vdb"), n);
    EXPECT_EQ(voxels("t.mxo"), n);
    EXPECT_EQ(voxels("back.vxd"), n);
    EXPECT_EQ(voxels("t.binvox"), n);
    EXPECT_EQ(voxels("fromBinvox.vdb"), n);
    ASSERT_EQ(runTool("convert t.vxd t.vox", dir).exitCode, 0);
    EXPECT_EQ(voxels("t.vox"), n);
    EXPECT_EQ(voxels("t.nvdb"), n);
    const RunResult fromNano = runTool("convert t.nvdb fromNano.mxo", dir);
    ASSERT_EQ(fromNano.exitCode, 0) << fromNano.output;
    EXPECT_EQ(voxels("fromNano.mxo"), n);
    // Rendering through each backend gives the same picture file.
    for (const char* f : {"t.vxd", "t.vdb", "t.mxo", "t.nvdb", "fromNano.mxo"})
        ASSERT_EQ(runTool(std::string("render ") + f + " -o " + f + ".png --size 40x30", dir).exitCode, 0);
    auto bytes = [&](const std::string& f) {
        std::ifstream in(dir.file(f), std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_EQ(bytes("t.vxd.png"), bytes("t.vdb.png"));
    EXPECT_EQ(bytes("t.vxd.png"), bytes("t.mxo.png"));
    EXPECT_EQ(bytes("t.vxd.png"), bytes("t.nvdb.png")) << "the .nvdb keeps colours and placement";
    EXPECT_EQ(bytes("t.vxd.png"), bytes("fromNano.mxo.png"));
}

// --store-normals through the tool: stored by convert and generate, kept by
// .mxo/.vxd/.vdb, rendered by default (and changing the image), dropped
// with a note by .binvox.
TEST(Cli, StoredNormalsFromConvertAndGenerateAreKeptAndRendered)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("tet.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    ASSERT_EQ(runTool("convert tet.obj t.mxo --res 48 --store-normals", dir).exitCode, 0);
    for (const char* out : {"t.vxd", "t.vdb"}) {
        const RunResult c = runTool(std::string("convert t.mxo ") + out, dir);
        ASSERT_EQ(c.exitCode, 0) << c.output;
        const RunResult i = runTool(std::string("info ") + out + " --json", dir);
        ASSERT_EQ(i.exitCode, 0) << i.output;
        const nlohmann::json j = nlohmann::json::parse(i.output);
        EXPECT_GT(j["volume"]["stored_normals"].get<int64_t>(), 100) << out;
        // A mesh's voxels carry contours, kept by the file.
        EXPECT_GT(j["volume"]["normal_contours"].get<int64_t>(), 50) << out;
        EXPECT_LE(j["volume"]["normal_contours"].get<int64_t>(), j["volume"]["stored_normals"].get<int64_t>());
    }
    const RunResult stored = runTool("render t.vdb -o s.png --size 96x72 --stats-json s.json", dir);
    ASSERT_EQ(stored.exitCode, 0) << stored.output;
    EXPECT_NE(stored.output.find("stored ("), std::string::npos) << stored.output;
    ASSERT_EQ(runTool("render t.vdb -o f.png --size 96x72 --normals face", dir).exitCode, 0);
    EXPECT_NE(vdbvox::test::readFile(dir.file("s.png")), vdbvox::test::readFile(dir.file("f.png")));
    // A mode that shades no surface says so, and does not claim the normals or the light.
    const RunResult average = runTool("render t.vdb -o a.png --size 96x72 --mode average --stats-json a.json", dir);
    ASSERT_EQ(average.exitCode, 0) << average.output;
    const nlohmann::json a = nlohmann::json::parse(vdbvox::test::readFile(dir.file("a.json")));
    EXPECT_EQ(a["render"]["normals"], "none (--mode average shades no surface)") << a.dump();
    EXPECT_EQ(a["render"]["lights"], "none (--mode average is unlit)") << a.dump();
    const RunResult binvox = runTool("convert t.mxo t.binvox", dir);
    ASSERT_EQ(binvox.exitCode, 0) << binvox.output;
    EXPECT_NE(binvox.output.find("cannot hold stored normals"), std::string::npos) << binvox.output;
    const RunResult nano = runTool("convert t.mxo t.nvdb", dir); // converted to vdb first, then written
    ASSERT_EQ(nano.exitCode, 0) << nano.output;
    EXPECT_NE(nano.output.find("nanovdb files cannot hold stored normals"), std::string::npos) << nano.output;
    const RunResult gen = runTool("generate sphere -o s.mxo --res 32 --store-normals --stats-json g.json", dir);
    ASSERT_EQ(gen.exitCode, 0) << gen.output;
    const nlohmann::json g = nlohmann::json::parse(vdbvox::test::readFile(dir.file("g.json")));
    EXPECT_GT(g["stages"]["stored_normals"].get<int64_t>(), 100);
    EXPECT_LT(g["stages"]["stored_normals"].get<int64_t>(), g["volume"]["active_voxels"].get<int64_t>())
        << "the sphere's interior carries no normals";
    EXPECT_EQ(g["volume"]["normal_contours"].get<int64_t>(), 0) << "a procedural gradient has no contours";
}

// A .vdb level set's SDF gradient through the tool: convert --store-normals
// keeps it, render --normals stored shades the level set with it directly
// (the same picture as its conversion), a fog refuses the flag.
TEST(Cli, LevelSetNormalsThroughConvertAndRender)
{
    REQUIRE_SHARED(sphere, "vdb/cortex_sphere.vdb");
    vdbvox::test::TempDir dir;
    const RunResult c = runTool("convert " + sphere + " s.mxo --store-normals", dir);
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const nlohmann::json j = nlohmann::json::parse(runTool("info s.mxo --json", dir).output);
    EXPECT_EQ(j["volume"]["stored_normals"].get<int64_t>(), j["volume"]["active_voxels"].get<int64_t>());
    for (const std::string& in : {sphere, std::string("s.mxo")}) {
        const RunResult r = runTool(
            "render " + in + " -o " + (in == sphere ? "ls" : "mxo") + ".png --size 96x72 --normals stored", dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
    }
    EXPECT_EQ(vdbvox::test::readFile(dir.file("ls.png")), vdbvox::test::readFile(dir.file("mxo.png")));
    ASSERT_EQ(runTool("render s.mxo -o face.png --size 96x72 --normals face", dir).exitCode, 0);
    EXPECT_NE(vdbvox::test::readFile(dir.file("face.png")), vdbvox::test::readFile(dir.file("mxo.png")));
    REQUIRE_SHARED(smoke, "vdb/cortex_smoke.vdb");
    const RunResult fog = runTool("convert " + smoke + " f.mxo --store-normals", dir);
    EXPECT_EQ(fog.exitCode, 1) << fog.output;
    EXPECT_NE(fog.output.find("not a level set"), std::string::npos) << fog.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("f.mxo")));
}

TEST(Cli, InfoDescribesMeshes)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("tet.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    const RunResult r = runTool("info tet.obj --json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["mesh"]["triangles"], 4);
    EXPECT_EQ(j["mesh"]["vertices"], 4);
    EXPECT_EQ(j["mesh"]["closed"], true);
    EXPECT_NE(j["mesh"]["closed_reason"].get<std::string>().find("convert --solid works"), std::string::npos);
    EXPECT_EQ(j["mesh"]["bounds_min"], nlohmann::json::array({0.0, 0.0, 0.0}));
    EXPECT_EQ(j["mesh"]["bounds_max"], nlohmann::json::array({1.0, 1.0, 1.0}));
    // An open mesh: false, and the reason.
    std::ofstream(dir.file("open.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    const nlohmann::json o = nlohmann::json::parse(runTool("info open.obj --json", dir).output);
    EXPECT_EQ(o["mesh"]["closed"], false);
    EXPECT_NE(o["mesh"]["closed_reason"].get<std::string>().find("3 boundary edges"), std::string::npos) << o.dump();
}

// The main job shows what the project is for: the scene in every backend,
// the same image from each, and one table of what each costs.
TEST(Cli, DemoComparesEveryBackend)
{
    vdbvox::test::TempDir dir;
    const RunResult r = runTool("demo --res 48 --size 96x54", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const char* f : {"out/demo.png", "out/demo.mxo", "out/demo-stats.json"})
        EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;
    EXPECT_NE(r.output.find("backend      voxels       memory    B/voxel   build_ms  render_ms   Mrays/s"),
              std::string::npos)
        << r.output;
    const nlohmann::json j =
        nlohmann::json::parse(vdbvox::test::readFile((dir.path() / "out/demo-stats.json").string()));
    std::set<std::string> names;
    for (const auto& b : j["backends"]) {
        names.insert(b["backend"].get<std::string>());
        EXPECT_EQ(b["voxels"], j["volume"]["active_voxels"]) << b.dump();
        EXPECT_GT(b["memory_bytes"].get<int64_t>(), 0);
        EXPECT_GT(b["render"]["rays_per_second"].get<double>(), 0.0);
    }
    EXPECT_EQ(names, (std::set<std::string>{"dag", "dense", "octree", "vdb"}));
    EXPECT_EQ(j["render"]["identical_across_backends"], true);
    EXPECT_GT(j["render"]["brick_bytes"].get<int64_t>(), 0) << "the octree's render uses its acceleration";
    // --backend picks the file that is saved.
    const RunResult dense = runTool("demo --res 16 --size 32x18 --backend dense --out-dir d", dir);
    ASSERT_EQ(dense.exitCode, 0) << dense.output;
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "d/demo.vxd"));
}

TEST(Cli, GenerateFromSceneFileAndShapeSpecs)
{
    vdbvox::test::TempDir dir;
    const RunResult scene = runTool("generate --scene \"" VDBVOX_SOURCE_DIR "/examples/csg-scene.json\" -o s.mxo", dir);
    ASSERT_EQ(scene.exitCode, 0) << scene.output;
    // The file's resolution (128) is used when --res is not given.
    EXPECT_NE(scene.output.find("128^3"), std::string::npos) << scene.output;
    const RunResult specs = runTool("generate --shape sphere:radius=0.8 --shape 'box:half_size=2;0.2;2,op=difference' "
                                    "--res 32 -o d.vxd",
                                    dir);
    ASSERT_EQ(specs.exitCode, 0) << specs.output;
    const auto v = vdbvox::BackendRegistry::global().open(dir.file("d.vxd"));
    EXPECT_TRUE(v->getVoxel(vdbvox::Coord(16, 16, 16)).isEmpty()) << "the slab is cut out";
    EXPECT_FALSE(v->getVoxel(vdbvox::Coord(16, 24, 16)).isEmpty());
}

TEST(Cli, AnimateWritesNumberedFramesGifAndStatistics)
{
    vdbvox::test::TempDir dir;
    const RunResult r = runTool("animate sphere -o . --res 24 --frames 4 --size 64x48 --backend dense --turn 90", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (int f = 0; f < 4; ++f)
        EXPECT_TRUE(std::filesystem::exists(dir.file("frame_000" + std::to_string(f) + ".png"))) << f;
    EXPECT_FALSE(std::filesystem::exists(dir.file("frame_0004.png")));
    EXPECT_EQ(vdbvox::Image::frameCount(dir.file("frame.gif")), 4);
    std::ifstream in(dir.file("frame-stats.json"));
    const nlohmann::json j = nlohmann::json::parse(in);
    ASSERT_EQ(j["frames"].size(), 4u);
    // Carving only removes voxels, and the first frame already cut into the sphere.
    uint64_t previous = ~uint64_t(0);
    for (const auto& f : j["frames"]) {
        EXPECT_LE(f["active_voxels"].get<uint64_t>(), previous);
        previous = f["active_voxels"].get<uint64_t>();
        EXPECT_GE(f["edit_ms"].get<double>(), 0.0);
    }
    EXPECT_EQ(j["summary"]["backend"], "dense");
    // Consecutive frames differ (the camera turns and the tunnel grows).
    EXPECT_GT(vdbvox::test::countDifferentPixels(vdbvox::Image::read(dir.file("frame_0000.png")),
                                                 vdbvox::Image::read(dir.file("frame_0003.png"))),
              50u);
}

TEST(Cli, ConvertVoxelsToBlockySmoothAndLodMeshes)
{
    vdbvox::test::TempDir dir;
    ASSERT_EQ(runTool("generate torus --res 32 -o t.mxo", dir).exitCode, 0);
    for (const char* args : {"convert t.mxo t.obj", "convert t.mxo s.ply --smooth",
                             "convert t.mxo s2.obj --smooth 2 --adaptivity 0.3", "convert t.mxo lod.obj --lod 3"}) {
        const RunResult r = runTool(args, dir);
        ASSERT_EQ(r.exitCode, 0) << args << "\n" << r.output;
    }
    const vdbvox::Mesh blocky = vdbvox::loadMesh(dir.file("t.obj"));
    const vdbvox::Mesh smooth = vdbvox::loadMesh(dir.file("s.ply"));
    const vdbvox::Mesh lod = vdbvox::loadMesh(dir.file("lod.obj"));
    EXPECT_GT(blocky.triangles.size(), 1000u);
    EXPECT_GT(smooth.triangles.size(), 1000u);
    EXPECT_EQ(lod.triangles.size() % 12, 0u) << "whole cubes";
    EXPECT_LT(lod.triangles.size(), blocky.triangles.size());
    // The exported mesh renders through the polygon baseline.
    const RunResult r = runTool("render t.obj --backend mesh -o t.png --size 64x48", dir);
    EXPECT_EQ(r.exitCode, 0) << r.output;
}

// The progress bar goes to stderr only when asked (or on a terminal): a
// redirected run (this test, CI, pipes) prints none.
TEST(Cli, ProgressBarOnlyWhenStderrIsATerminalOrForced)
{
    vdbvox::test::TempDir dir;
    const RunResult quiet = runTool("generate sphere --res 16 -o a.vxd", dir);
    ASSERT_EQ(quiet.exitCode, 0) << quiet.output;
    EXPECT_EQ(quiet.output.find("generating ["), std::string::npos) << quiet.output;
    const RunResult forced = runTool("generate sphere --res 16 -o b.vxd", dir, "VDBVOX_PROGRESS=always");
    ASSERT_EQ(forced.exitCode, 0) << forced.output;
    EXPECT_NE(forced.output.find("generating [##############################] 100%"), std::string::npos)
        << forced.output;
}

// Image files go through a plugin loaded on demand (core/image/src/image_codec.h):
// commands that touch no image never need it, and without it an image
// command fails with a sentence naming the plugin, leaving no file behind.
TEST(Cli, ImagePluginLoadsOnlyForImagesAndItsAbsenceIsExplained)
{
    vdbvox::test::TempDir dir;
    const std::string noPlugin = "VDBVOX_IMAGE_PLUGIN=" + dir.file("missing.so");
    const RunResult gen = runTool("generate torus --res 32 -o t.mxo", dir, noPlugin);
    ASSERT_EQ(gen.exitCode, 0) << gen.output;
    const RunResult conv = runTool("convert t.mxo t.vdb", dir, noPlugin);
    ASSERT_EQ(conv.exitCode, 0) << conv.output;
    const RunResult info = runTool("info t.vdb", dir, noPlugin);
    ASSERT_EQ(info.exitCode, 0) << info.output;

    const RunResult render = runTool("render t.mxo -o t.png", dir, noPlugin);
    EXPECT_EQ(render.exitCode, 1) << render.output;
    EXPECT_NE(render.output.find("libvdbvox_image_io.so, which could not be loaded"), std::string::npos)
        << render.output;
    EXPECT_NE(render.output.find("missing.so: no such file"), std::string::npos) << render.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("t.png")));

    const RunResult rendered = runTool("render t.mxo -o t.png --size 64x48", dir); // found beside the program
    ASSERT_EQ(rendered.exitCode, 0) << rendered.output;
    EXPECT_TRUE(std::filesystem::exists(dir.file("t.png")));
}

TEST(Cli, CompareBackendsAndTheMeshBaseline)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("tet.obj"))
        << "v -1 -1 -1\nv 1 -1 -1\nv 0 1 -1\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    ASSERT_EQ(runTool("convert tet.obj tet.mxo --res 64 --solid", dir).exitCode, 0);
    const RunResult same =
        runTool("compare tet.mxo tet.mxo --backend-b dense -o same.png --size 80x60 --stats-json s.json", dir);
    ASSERT_EQ(same.exitCode, 0) << same.output;
    std::ifstream in(dir.file("s.json"));
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["psnr_db"], "inf") << "the same voxels in two backends render identically";
    EXPECT_EQ(j["differing_pixels"], 0.0);
    const vdbvox::Image side = vdbvox::Image::read(dir.file("same.png"));
    EXPECT_EQ(side.width(), 160);
    EXPECT_EQ(side.height(), 60);

    // Polygons against their voxels: close (the voxels are a 64^3 staircase of
    // the same shape) but not identical.
    const RunResult poly = runTool("compare tet.obj tet.mxo -o poly.png --size 80x60 --stats-json p.json", dir);
    ASSERT_EQ(poly.exitCode, 0) << poly.output;
    std::ifstream pin(dir.file("p.json"));
    const nlohmann::json p = nlohmann::json::parse(pin);
    ASSERT_TRUE(p["psnr_db"].is_number()) << p.dump();
    EXPECT_GT(p["psnr_db"].get<double>(), 12.0);
    EXPECT_GT(p["differing_pixels"].get<double>(), 0.0);
    EXPECT_LT(p["differing_pixels"].get<double>(), 0.5);
}

// A camera inside the volume is reported; one that cannot show it fails the
// render with the reason and writes nothing (an image of background only is
// an empty result), unless --allow-empty asks for that image.
TEST(Cli, CameraInsideOrFacingAwayIsReported)
{
    vdbvox::test::TempDir dir;
    ASSERT_EQ(runTool("generate sphere --res 16 -o s.vxd", dir).exitCode, 0);
    const RunResult inside = runTool("render s.vxd -o in.png --camera 0,0,0 --look-at 1,0,0 --size 32x32", dir);
    EXPECT_EQ(inside.exitCode, 0) << inside.output;
    EXPECT_NE(inside.output.find("inside the volume's bounds"), std::string::npos) << inside.output;
    const std::string awayArgs = "render s.vxd -o away.png --camera 5,0,0 --look-at 10,0,0 --size 32x32";
    const RunResult away = runTool(awayArgs, dir);
    EXPECT_NE(away.exitCode, 0) << away.output;
    EXPECT_NE(away.output.find("every pixel of the 32x32 image is background"), std::string::npos) << away.output;
    EXPECT_NE(away.output.find("the camera faces away from the volume"), std::string::npos) << away.output;
    EXPECT_NE(away.output.find("--allow-empty"), std::string::npos) << away.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("away.png"))) << "nothing written";
    const RunResult allowed = runTool(awayArgs + " --allow-empty", dir);
    EXPECT_EQ(allowed.exitCode, 0) << allowed.output;
    const vdbvox::Image img = vdbvox::Image::read(dir.file("away.png"));
    for (const auto& p : img.pixels()) ASSERT_EQ(p.w, 0.0f) << "background only";
    // The same for the polygon baseline, looking away from its mesh.
    std::ofstream(dir.file("tet.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    const RunResult meshAway =
        runTool("render tet.obj --backend mesh -o mesh.png --camera 5,0,0 --look-at 10,0,0 --size 32x32", dir);
    EXPECT_NE(meshAway.exitCode, 0) << meshAway.output;
    EXPECT_NE(meshAway.output.find("is background"), std::string::npos) << meshAway.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("mesh.png")));
    EXPECT_EQ(runTool("render tet.obj --backend mesh -o mesh.png --size 32x32", dir).exitCode, 0);
    const RunResult normal = runTool("render s.vxd -o n.png --size 32x32", dir);
    EXPECT_EQ(normal.output.find("camera_placement"), std::string::npos);
    EXPECT_EQ(normal.output.find("faces away"), std::string::npos);
}

// animate fails when its first frame shows nothing (before writing any
// frame or the GIF), and compare when neither render does (two background
// images are "identical"); --allow-empty writes them anyway.  (A compare
// with one side empty stands: that is a difference, and reported.)
TEST(Cli, AnimateAndCompareRefuseFramesShowingNothing)
{
    vdbvox::test::TempDir dir;
    ASSERT_EQ(runTool("generate sphere --res 16 -o s.vxd", dir).exitCode, 0);
    const std::string away = " --camera 5,0,0 --look-at 10,0,0 --size 32x32";
    const RunResult anim = runTool("animate s.vxd -o frames --frames 2" + away, dir);
    EXPECT_NE(anim.exitCode, 0) << anim.output;
    EXPECT_NE(anim.output.find("every pixel of the 32x32 image is background"), std::string::npos) << anim.output;
    EXPECT_NE(anim.output.find("--allow-empty"), std::string::npos) << anim.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("frames/frame_0000.png"))) << "no frame written";
    EXPECT_FALSE(std::filesystem::exists(dir.file("frames/frame.gif"))) << "no GIF left";
    EXPECT_EQ(runTool("animate s.vxd -o frames --frames 2 --allow-empty" + away, dir).exitCode, 0);
    EXPECT_TRUE(std::filesystem::exists(dir.file("frames/frame_0001.png")));
    EXPECT_EQ(runTool("animate s.vxd -o aimed --frames 2 --size 32x32", dir).exitCode, 0);

    const RunResult both = runTool("compare s.vxd s.vxd --backend-b dense -o c.png" + away, dir);
    EXPECT_NE(both.exitCode, 0) << both.output;
    EXPECT_NE(both.output.find("every pixel of both 32x32 images is background"), std::string::npos) << both.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("c.png")));
    EXPECT_EQ(runTool("compare s.vxd s.vxd --backend-b dense -o c.png --allow-empty" + away, dir).exitCode, 0);
    EXPECT_EQ(runTool("compare s.vxd s.vxd --backend-b dense -o aimed.png --size 32x32", dir).exitCode, 0);
}
