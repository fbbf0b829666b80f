// test_cli_results.cpp — what a command writes is what was asked for: a mesh
// goes to a cube mesh in one step, the smooth isosurface of a one-voxel shell
// is a closed surface (never an empty file with exit 0), and a sparse volume
// is generated within a memory limit that the dense grid of the same size
// would exceed.
#include "cli/cli_runner.h"
#include "test_util.h"

#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

using vdbvox::test::infoJson;
using vdbvox::test::RunResult;
using vdbvox::test::runTool;
using vdbvox::test::writeSphereObj;

// `convert mesh cubes.obj --res N` voxelizes and exports in one command: the
// same file as the two steps through an .mxo.
TEST(CliResults, MeshToCubeMeshInOneStep)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    const RunResult one = runTool("convert ball.obj cubes.obj --res 16", dir);
    ASSERT_EQ(one.exitCode, 0) << one.output;
    ASSERT_EQ(runTool("convert ball.obj ball.mxo --res 16", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert ball.mxo two-step.obj", dir).exitCode, 0);
    const std::string cubes = vdbvox::test::readFile(dir.file("cubes.obj"));
    EXPECT_FALSE(cubes.empty());
    EXPECT_EQ(cubes, vdbvox::test::readFile(dir.file("two-step.obj")));
    const vdbvox::Mesh m = vdbvox::loadMesh(dir.file("cubes.obj"));
    EXPECT_GT(m.triangles.size(), 500u);
    vdbvox::DVec3 lo, hi;
    m.bounds(lo, hi);
    // The voxels cover the unit sphere, at most a voxel (2/14 with padding) beyond.
    for (int a = 0; a < 3; ++a) {
        EXPECT_LE(lo[a], -1.0);
        EXPECT_GE(lo[a], -1.0 - 2.0 / 14.0);
        EXPECT_GE(hi[a], 1.0);
        EXPECT_LE(hi[a], 1.0 + 2.0 / 14.0);
    }
}

// A surface voxelization is a one-voxel shell: its smooth isosurface is a
// closed mesh on both sides of the shell, not zero triangles.
TEST(CliResults, SmoothIsosurfaceOfAShellIsClosed)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    ASSERT_EQ(runTool("convert ball.obj shell.mxo --res 64 --thin", dir).exitCode, 0);
    for (const char* blur : {"0", "1", "2"}) {
        const std::string out = std::string("iso") + blur + ".obj";
        const RunResult r = runTool("convert shell.mxo " + out + " --smooth " + blur, dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const nlohmann::json m = infoJson(out, dir, "mesh");
        EXPECT_GT(m["triangles"].get<int64_t>(), 1000) << "blur " << blur;
        EXPECT_TRUE(m["closed"].get<bool>()) << "blur " << blur << ": " << m["closed_reason"];
    }
}

// A level set's narrow band (a shell of distances) meshes the same way.
TEST(CliResults, SmoothIsosurfaceOfALevelSet)
{
    REQUIRE_SHARED(sphere, "vdb/cortex_sphere.vdb");
    vdbvox::test::TempDir dir;
    const RunResult r = runTool("convert " + sphere + " ls.obj --smooth", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json m = infoJson("ls.obj", dir, "mesh");
    EXPECT_GT(m["triangles"].get<int64_t>(), 1000);
    EXPECT_TRUE(m["closed"].get<bool>()) << m["closed_reason"];
}

// What a sparse generation holds is checked as it fills, not estimated from
// its bounding box: a 320^3 ball fits 200 MiB as an octree (its tree is a few
// MiB), where the box-sized estimate (32 B a voxel: 537 MB) refused it.
TEST(CliResults, SparseGenerationFitsWhereItsDenseGridWouldNot)
{
    vdbvox::test::TempDir dir;
    const RunResult octree = runTool("generate sphere --res 320 -o s.mxo --max-memory 200M", dir);
    ASSERT_EQ(octree.exitCode, 0) << octree.output;
    const RunResult info = runTool("info s.mxo --json", dir);
    const nlohmann::json v = nlohmann::json::parse(info.output)["volume"];
    EXPECT_GT(v["active_voxels"].get<int64_t>(), 8000000);
    EXPECT_LT(v["memory_bytes"].get<int64_t>(), 16 << 20);
}

// animate edits any voxel file or mesh, not only procedural shapes, and
// creates its output folder as demo does.
TEST(CliResults, AnimateEditsFilesIntoANewFolder)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    ASSERT_EQ(runTool("convert ball.obj ball.mxo --res 48 --solid", dir).exitCode, 0);
    for (const std::string source : {"ball.mxo", "ball.obj"}) {
        const std::string out = "new/" + source + "-frames";
        const RunResult r =
            runTool("animate " + source + " -o " + out + " --frames 3 --size 64x48 --from 0,0,-1 --to 0,0,1" +
                        (source == "ball.obj" ? " --res 40" : ""),
                    dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const nlohmann::json stats = nlohmann::json::parse(vdbvox::test::readFile(dir.file(out + "/frame-stats.json")));
        const auto& frames = stats["frames"];
        ASSERT_EQ(frames.size(), 3u);
        // The carving tool runs through the ball along z (the camera's axis),
        // piercing the back first and the front in the last frame.
        EXPECT_GT(frames[0]["voxels_written"].get<int64_t>(), 0) << source;
        EXPECT_LT(frames[2]["active_voxels"].get<int64_t>(), frames[0]["active_voxels"].get<int64_t>()) << source;
        EXPECT_TRUE(vdbvox::test::readFile(dir.file(out + "/frame_0000.png")) !=
                    vdbvox::test::readFile(dir.file(out + "/frame_0002.png")))
            << source << ": the front was carved, the last frame must show it";
        EXPECT_FALSE(vdbvox::test::readFile(dir.file(out + "/frame.gif")).empty());
    }
}

// A .vox has no voxel size: compared with the .mxo it came from, the two sit
// in different places.  compare says so; --align frames each in its own
// bounds, and the voxels are then the same image.
TEST(CliResults, CompareWarnsWhenBoundsDifferAndAlignFramesEach)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    ASSERT_EQ(runTool("convert ball.obj ball.mxo --res 32", dir).exitCode, 0);
    ASSERT_EQ(runTool("convert ball.mxo ball.vox", dir).exitCode, 0);
    const RunResult plain = runTool("compare ball.mxo ball.vox -o c.png --size 96x64 --stats-json c.json", dir);
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_NE(plain.output.find("warning: the sources' world bounds differ"), std::string::npos) << plain.output;
    const nlohmann::json unaligned = nlohmann::json::parse(vdbvox::test::readFile(dir.file("c.json")));
    ASSERT_TRUE(unaligned["psnr_db"].is_number());
    EXPECT_LT(unaligned["psnr_db"].get<double>(), 30.0);

    const RunResult aligned =
        runTool("compare ball.mxo ball.vox -o a.png --size 96x64 --align --stats-json a.json", dir);
    ASSERT_EQ(aligned.exitCode, 0) << aligned.output;
    EXPECT_EQ(aligned.output.find("bounds differ"), std::string::npos) << aligned.output;
    const nlohmann::json j = nlohmann::json::parse(vdbvox::test::readFile(dir.file("a.json")));
    EXPECT_EQ(j["psnr_db"], "inf") << "the same voxels, each framed in its own bounds";
    EXPECT_EQ(j["differing_pixels"].get<double>(), 0.0);
}

// compare splits the difference as a viewer sees it: the shading where both
// images cover a pixel, and the silhouette where one does.  A mesh against its
// own voxels at 4 samples per pixel: the outline pixels disagree a little,
// the shading (cube faces against a smooth sphere) more; the same file twice
// agrees everywhere.
TEST(CliResults, CompareReportsShadingAndSilhouetteApart)
{
    vdbvox::test::TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    ASSERT_EQ(runTool("convert ball.obj ball.mxo --res 48", dir).exitCode, 0);
    const RunResult r = runTool("compare ball.obj ball.mxo -o c.png --size 96x64 --spp 4 --stats-json c.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("shading_psnr_db"), std::string::npos) << r.output;
    const nlohmann::json j = nlohmann::json::parse(vdbvox::test::readFile(dir.file("c.json")));
    ASSERT_TRUE(j["psnr_db"].is_number() && j["shading_psnr_db"].is_number()) << j;
    EXPECT_GT(j["both_covered_pixels"].get<double>(), 0.1);
    EXPECT_GT(j["silhouette_pixels"].get<double>(), 0.0);
    EXPECT_LT(j["silhouette_pixels"].get<double>(), 0.05);
    EXPECT_LT(j["shading_psnr_db"].get<double>(), j["psnr_db"].get<double>())
        << "the background, equal in both, lifts the whole-image figure";
    ASSERT_EQ(runTool("compare ball.mxo ball.mxo -o s.png --size 96x64 --stats-json s.json", dir).exitCode, 0);
    const nlohmann::json same = nlohmann::json::parse(vdbvox::test::readFile(dir.file("s.json")));
    EXPECT_EQ(same["shading_psnr_db"], "inf");
    EXPECT_EQ(same["silhouette_pixels"].get<double>(), 0.0);
}
