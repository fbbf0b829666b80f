// test_cli_solid.cpp — `convert --solid` as a user meets it: which method
// decided the inside and why (stderr and --stats-json), the exact path's
// refusal on request, and point clouds with and without normals.
#include "cli/cli_runner.h"
#include "test_util.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <utility>

using namespace vdbvox::test;

namespace {

/// The sphere of writeSphereObj without its last face: 3 boundary edges.
void writeOpenSphereObj(const std::string& path)
{
    const vdbvox::Mesh m = uvSphere(vdbvox::DVec3(0.0), 1.0, 24, 48);
    std::ofstream out(path);
    for (const auto& p : m.positions) out << "v " << p.x << ' ' << p.y << ' ' << p.z << "\n";
    for (size_t t = 0; t + 1 < m.triangles.size(); ++t)
        out << "f " << m.triangles[t][0] + 1 << ' ' << m.triangles[t][1] + 1 << ' ' << m.triangles[t][2] + 1 << "\n";
}

/// `n` points on the unit sphere (a Fibonacci lattice) as .xyz, with outward normals when `normals`.
void writeSphereCloud(const std::string& path, int n, bool normals, const std::string& badNormal = "")
{
    std::ofstream out(path);
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z), phi = i * 2.399963229728653;
        const double x = r * std::cos(phi), y = r * std::sin(phi);
        out << x << ' ' << y << ' ' << z;
        if (normals)
            out << ' '
                << (i == 7 && !badNormal.empty()
                        ? badNormal
                        : std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z));
        out << "\n";
    }
}

nlohmann::json stages(const TempDir& dir)
{
    return nlohmann::json::parse(contents(dir.file("stats.json")))["stages"];
}

} // namespace

TEST(CliSolid, OpenMeshIsFilledByWindingNumberAndSaysWhy)
{
    TempDir dir;
    writeOpenSphereObj(dir.file("open.obj"));
    const RunResult r = runTool("convert open.obj open.mxo --res 48 --solid --stats-json stats.json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("3 boundary edges: inside by winding number"), std::string::npos) << r.output;
    const auto s = stages(dir);
    EXPECT_EQ(s["solid_method"], "winding");
    EXPECT_EQ(s["solid_reason"], "3 boundary edges: inside by winding number");
    EXPECT_GT(s["evaluations_per_solid_voxel"].get<double>(), 0.0);
    EXPECT_LT(s["evaluations_per_solid_voxel"].get<double>(), 0.5);
    // The ball of radius 23 voxels (48 with the padding, 46 across): ~51k voxels.
    const double voxels = infoJson("open.mxo", dir)["active_voxels"].get<double>();
    EXPECT_NEAR(voxels, 4.0 / 3.0 * 3.14159265 * 23.0 * 23.0 * 23.0, 0.03 * 51000.0);
}

TEST(CliSolid, ExactOnRequestRefusesHolesAndAutoTakesParityOnClosedMeshes)
{
    TempDir dir;
    writeOpenSphereObj(dir.file("open.obj"));
    writeSphereObj(dir.file("closed.obj"));
    const RunResult refused = runTool("convert open.obj open.mxo --res 48 --solid=exact", dir);
    EXPECT_EQ(refused.exitCode, 1);
    EXPECT_NE(refused.output.find("3 boundary edges"), std::string::npos) << refused.output;
    EXPECT_NE(refused.output.find("--solid=exact has no inside to fill"), std::string::npos) << refused.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("open.mxo")));
    const RunResult closed = runTool("convert closed.obj closed.mxo --res 48 --solid --stats-json stats.json", dir);
    ASSERT_EQ(closed.exitCode, 0) << closed.output;
    EXPECT_EQ(stages(dir)["solid_method"], "exact");
    EXPECT_NE(closed.output.find("closed and consistently oriented: inside by exact parity"), std::string::npos);
    const RunResult forced = runTool("convert closed.obj forced.mxo --res 48 --solid=winding", dir);
    ASSERT_EQ(forced.exitCode, 0) << forced.output;
    EXPECT_EQ(infoJson("closed.mxo", dir)["active_voxels"], infoJson("forced.mxo", dir)["active_voxels"]);
    const RunResult bogus = runTool("convert closed.obj x.mxo --solid=sometimes", dir);
    EXPECT_EQ(bogus.exitCode, 2) << bogus.output;
}

TEST(CliSolid, PointClouds)
{
    TempDir dir;
    writeSphereCloud(dir.file("ball.xyz"), 20000, true);
    writeSphereCloud(dir.file("bare.xyz"), 20000, false);
    writeSphereCloud(dir.file("nan.xyz"), 2000, true, "nan 0 1");
    writeSphereCloud(dir.file("one.xyz"), 1, true);
    ASSERT_EQ(runTool("convert bare.xyz surface.mxo --res 48", dir).exitCode, 0);
    const double shell = infoJson("surface.mxo", dir)["active_voxels"].get<double>();
    EXPECT_GT(shell, 5000.0); // a one-voxel shell of radius 23: ~6.6k voxels
    const RunResult solid = runTool("convert ball.xyz ball.mxo --res 48 --solid --stats-json stats.json", dir);
    ASSERT_EQ(solid.exitCode, 0) << solid.output;
    EXPECT_EQ(stages(dir)["solid_method"], "winding");
    // The ball (~51k voxels) and the occupied shell around it (half of it outside the sphere).
    const double ball = infoJson("ball.mxo", dir)["active_voxels"].get<double>();
    EXPECT_GT(ball, 0.98 * 51000.0);
    EXPECT_LT(ball, 51000.0 + shell);
    // Refusals: exit 1, one sentence naming what is wrong, no output file.
    const std::pair<const char*, const char*> refusals[] = {
        {"convert bare.xyz bare.mxo --res 48 --solid", "bare.xyz: the point cloud has no normals"},
        {"convert nan.xyz nan.mxo --res 48 --solid", "nan.xyz:8: a normal component is not finite"},
        {"convert one.xyz one.mxo --res 48 --solid",
         "one.xyz: the point cloud has no extent (its 1 point is at one position)"},
        {"render ball.xyz --backend mesh -o ball.png", "ball.xyz: a point cloud (vertices, no faces)"}};
    for (const auto& [command, message] : refusals) {
        const RunResult r = runTool(command, dir);
        EXPECT_EQ(r.exitCode, 1) << command;
        EXPECT_NE(r.output.find(message), std::string::npos) << command << ": " << r.output;
    }
    const nlohmann::json info = infoJson("ball.xyz", dir, "mesh");
    EXPECT_EQ(info["kind"], "point cloud");
    EXPECT_EQ(info["normals"], "yes");
    for (const char* f : {"bare.mxo", "nan.mxo", "one.mxo", "ball.png"})
        EXPECT_FALSE(std::filesystem::exists(dir.file(f))) << f;
}
