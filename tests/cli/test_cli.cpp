// test_cli.cpp — the vdbvox executable end to end: exit codes, messages, and
// that failed runs leave no output behind.  Runs the real binary (VDBVOX_EXE).
#include "../test_util.h"

#include "vdbvox/dense_volume.h"
#include "vdbvox/image.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#if !defined(_WIN32)
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

namespace {

struct RunResult {
    int exitCode = -1;
    std::string output; ///< stdout and stderr together
};

/// Runs the tool in `dir`; `env` ("NAME=value ...") is set for it alone.
RunResult runTool(const std::string& args, const vdbvox::test::TempDir& dir, const std::string& env = "")
{
    const std::string log = dir.file("log.txt");
    const std::string cmd =
        "cd \"" + dir.path().string() + "\" && " + env + " \"" VDBVOX_EXE "\" " + args + " > \"" + log + "\" 2>&1";
    const int status = std::system(cmd.c_str());
    RunResult r;
#if defined(_WIN32)
    r.exitCode = status;
#else
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
#endif
    std::ifstream in(log);
    r.output.assign(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(log);
    return r;
}

struct BadCase {
    const char* name;
    const char* args;
    int exitCode;
    const char* message; ///< a fragment of the expected message
};

// {{VXD}} is replaced by a valid small .vxd, {{BAD}} by a corrupted one.
const BadCase kBadCases[] = {
    {"NoSubcommand", "", 2, "subcommand"},
    {"UnknownSubcommand", "frobnicate", 2, "frobnicate"},
    {"UnknownFlag", "render {{VXD}} -o a.png --frobnicate", 2, "frobnicate"},
    {"MissingInput", "render missing.vxd -o a.png", 1, "missing.vxd: no such file"},
    {"MissingOutputFlag", "render {{VXD}}", 2, "--output"},
    {"OutputFolderMissing", "render {{VXD}} -o nowhere/a.png", 1, "does not exist"},
    {"OutputFormatUnknown", "render {{VXD}} -o a.xyz", 1, "cannot write"},
    {"CorruptedInput", "render {{BAD}} -o a.png", 1, "checksum mismatch"},
    {"ZeroSize", "render {{VXD}} -o a.png --size 0x0", 2, "--size"},
    {"BadSize", "render {{VXD}} -o a.png --size big", 2, "WIDTHxHEIGHT"},
    {"UnknownMode", "render {{VXD}} -o a.png --mode sketch", 2, "unknown render mode"},
    {"BadLight", "render {{VXD}} -o a.png --light 1,2", 2, "--light"},
    {"CudaWithoutCuda", "render {{VXD}} -o a.png --device cuda", 1, "cuda"},
    {"UnknownDevice", "render {{VXD}} -o a.png --device tpu", 2, "unknown --device"},
    {"UnknownBackend", "render {{VXD}} -o a.png --backend magic", 2, "unknown backend"},
    {"ZeroResolution", "generate sphere -o s.vxd --res 0", 2, "--res must be"},
    {"AbsurdResolution", "generate box -o s.vxd --res 60000", 1, "would need"},
    {"OverMemoryLimit", "generate sphere -o s.vxd --res 128 --max-memory 1M", 1, "would need 8.00 MiB"},
    {"BadMemoryLimit", "generate sphere -o s.vxd --max-memory lots", 2, "not a size"},
    {"UnknownShape", "generate teapot -o s.vxd", 2, "unknown shape 'teapot'"},
    {"UnknownParameter", "generate sphere -o s.vxd --param height=1", 2, "valid: center, radius"},
    {"NoBackendForExtension", "generate sphere -o s.unknown", 2, "--backend"},
    {"GenerateFolderMissing", "generate sphere -o nowhere/s.vxd --res 8", 1, "does not exist"},
    {"InfoNotAVoxelFile", "info log-free.txt", 1, "not a voxel file"},
    {"ConvertNvdbNeedsVdb", "convert {{VXD}} x.nvdb --backend octree", 2, ".nvdb files hold NanoVDB"},
    {"ConvertSameFile", "convert {{VXD}} ./good.vxd", 2, "same file"},
    {"ConvertExtensionMismatch", "convert {{VXD}} x.mxo --backend vdb", 2, "belongs to the 'octree' backend"},
    {"ConvertMissingInput", "convert nothing.vdb x.mxo", 1, "nothing.vdb: no such file"},
    {"MeshBackendOnVoxels", "render {{VXD}} -o a.png --backend mesh", 2, "renders a polygon mesh"},
    {"MeshWithoutMeshBackend", "render m.obj -o a.png", 2, "render it with --backend mesh"},
    {"SolidNeedsAMesh", "convert {{VXD}} x.mxo --solid", 2, "--solid applies to mesh input"},
    {"ThinAndSolid", "convert m.obj x.mxo --thin --solid", 2, "--thin is a surface mode"},
    {"SolidOpenMesh", "convert open.obj x.mxo --solid", 1, "3 boundary edges"},
    {"UnknownNormals", "render {{VXD}} -o a.png --normals bumpy", 2, "--normals must be 'face' or 'gradient'"},
    {"NegativeOrtho", "render {{VXD}} -o a.png --ortho -1", 2, "--ortho must be a positive width"},
    {"NoClobberRender", "render {{VXD}} -o log-free.txt.png --no-clobber", 1, "--no-clobber refuses"},
    {"NoClobberGenerate", "generate sphere --res 8 -o good.vxd --no-clobber", 1, "good.vxd: already exists"},
    {"NoClobberConvert", "convert {{VXD}} bad.vxd --no-clobber", 1, "bad.vxd: already exists"},
    {"LodNeedsOctree", "render {{VXD}} -o a.png --lod 2", 2, "--lod needs the octree backend"},
    {"LodTooDeep", "render {{VXD}} -o a.png --backend octree --lod 9", 2, "deeper than the tree"},
    {"MeshExportLodNeedsOctree", "convert {{VXD}} x.obj --lod 2", 2, "--lod exports octree nodes"},
    {"MeshToMesh", "convert m.obj x.ply", 2, "m.obj is already a mesh"},
    {"SmoothNeedsMeshOutput", "convert {{VXD}} x.mxo --smooth 1", 2, "apply to mesh output (.obj .ply)"},
    {"MeshExportCorruptInput", "convert {{BAD}} x.obj", 1, "checksum mismatch"},
    {"RenderImageOverMemory", "render {{VXD}} -o a.png --size 32768x32768 --max-memory 1G", 1,
     "a 32768x32768 image would need 16.0 GiB, more than the memory limit of 1.00 GiB"},
    {"BinvoxRunsOverMemory", "info full.binvox --max-memory 10M", 1,
     "full.binvox: its 16777216 occupied voxels would need"},
    {"InfoBadMemory", "info {{VXD}} --max-memory lots", 2, "not a size"},
    {"NaNVertex", "convert nan.obj x.mxo", 1, "nan.obj:2: y is not finite ('nan')"},
    {"InfiniteStlVertex", "convert inf.stl x.mxo", 1, "inf.stl:4: x is not finite"},
    {"ForgedOffCount", "info forged.off", 1, "forged.off:3: file ends after 1 of 2000000000 vertices"},
    {"OutputIsAFolder", "generate sphere --res 8 -o folder.vxd", 1, "folder.vxd: is a folder, expected a file name"},
    {"ImageOutputIsAFolder", "render {{VXD}} -o folder.png", 1, "folder.png: is a folder"},
    {"MeshOutputIsAFolder", "convert {{VXD}} folder.obj", 1, "folder.obj: is a folder"},
    // Not an error: the mesh still converts, with the material's Kd colour and a warning.
    {"MissingTextureWarns", "convert tex.obj tex.mxo --res 8", 0, "texture 'gone.png' cannot be used"},
    {"CompareMeshInVoxelBackend", "compare m.obj {{VXD}} -o c.png --backend-a vdb", 2,
     "m.obj is a mesh: it is compared through the Embree baseline"},
    {"CompareMeshModeMip", "compare m.obj {{VXD}} -o c.png --mode mip", 2,
     "the mesh baseline renders --mode first only"},
    {"CompareMissingInput", "compare {{VXD}} nothing.vxd -o c.png", 1, "nothing.vxd: no such file"},
    {"CompareBadOutput", "compare {{VXD}} {{VXD}} -o c.xyz", 1, "cannot write"},
    {"SceneUnknownShape", "generate --scene bad-scene.json -o s.vxd", 1, "bad-scene.json:3:13: unknown shape 'sphre'"},
    {"SceneSyntax", "generate --scene syntax.json -o s.vxd", 1, "syntax.json:2:11: invalid JSON"},
    {"SceneMissing", "generate --scene none.json -o s.vxd", 1, "none.json: cannot open the scene file"},
    {"SceneTwoSources", "generate sphere --shape box -o s.vxd", 2, "give the scene one way"},
    {"ShapeSpecBadOp", "generate --shape sphere --shape box:op=xor -o s.vxd", 2,
     "--shape 'box:op=xor': unknown CSG op 'xor'"},
    {"ShapeSpecBadParameter", "generate --shape torus:radius=1 -o s.vxd", 2, "valid: center, major, minor"},
    {"UnknownPalette", "generate sphere --palette plaid -o s.vxd", 2, "unknown palette 'plaid'"},
    {"AnimateFolderMissing", "animate sphere -o nowhere --frames 2 --res 8", 1,
     "nowhere: the output folder does not exist"},
    {"AnimateZeroFrames", "animate sphere -o . --frames 0", 2, "--frames must be 1.."},
    {"AnimateUnknownEdit", "animate sphere -o . --res 8 --edit explode", 2,
     "unknown edit 'explode' (known: none, carve, grow, move)"},
    {"AnimateBadTool", "animate sphere -o . --res 8 --tool cube", 2, "unknown shape 'cube'"},
    {"AnimateUnknownBackend", "animate sphere -o . --res 8 --backend magic", 2, "unknown backend"},
    {"AnimateNoClobber", "animate sphere -o . --res 8 --frames 3 --prefix anim --no-clobber", 1,
     "anim_0001.png: already exists"},
};

// Readable test names in ctest output instead of gtest's byte dump.
void PrintTo(const BadCase& c, std::ostream* os)
{
    *os << c.name;
}

class CliBadInput : public ::testing::TestWithParam<BadCase> {};

} // namespace

TEST_P(CliBadInput, ExitsWithCodeAndMessageAndLeavesNoFile)
{
    const BadCase& c = GetParam();
    vdbvox::test::TempDir dir;
    vdbvox::DenseVolume v(vdbvox::CoordBBox::fromDim(8, 8, 8), vdbvox::Transform(0.25, vdbvox::DVec3(-1.0)));
    v.setVoxel(vdbvox::Coord(4, 4, 4), vdbvox::Rgba8(255, 0, 0, 255));
    v.save(dir.file("good.vxd"));
    v.save(dir.file("bad.vxd"));
    {
        std::fstream f(dir.file("bad.vxd"), std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(-2, std::ios::end);
        f.put('\x7f');
    }
    std::ofstream(dir.file("log-free.txt")) << "plain text";
    std::ofstream(dir.file("log-free.txt.png")) << "an existing output";
    std::ofstream(dir.file("m.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    std::ofstream(dir.file("open.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::ofstream(dir.file("bad-scene.json")) << "{\n \"shapes\": [\n  {\"shape\": \"sphre\"}\n ]\n}\n";
    std::ofstream(dir.file("syntax.json")) << "{\n \"shapes\" [1]}\n";
    std::ofstream(dir.file("anim_0001.png")) << "an existing frame";
    std::ofstream(dir.file("nan.obj")) << "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n";
    std::ofstream(dir.file("inf.stl")) << "solid s\nfacet normal 0 0 1\nouter loop\nvertex inf 0 0\nvertex 1 0 0\n"
                                          "vertex 0 1 0\nendloop\nendfacet\nendsolid s\n";
    std::ofstream(dir.file("tex.mtl")) << "newmtl t\nKd 1 0 0\nmap_Kd gone.png\n";
    std::ofstream(dir.file("tex.obj")) << "mtllib tex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                          "usemtl t\nf 1/1 2/2 3/3\n";
    std::ofstream(dir.file("forged.off")) << "OFF\n2000000000 1 0\n0 0 0\n"; // a count no file of this size holds
    for (const char* folder : {"folder.vxd", "folder.png", "folder.obj"})
        std::filesystem::create_directory(dir.file(folder));
    {
        // A 256^3 binvox grid, every voxel set: 131 KB of runs for 16.8 M voxels.
        std::ofstream f(dir.file("full.binvox"), std::ios::binary);
        f << "#binvox 1\ndim 256 256 256\ntranslate 0 0 0\nscale 1\ndata\n";
        uint64_t left = uint64_t(256) * 256 * 256;
        while (left > 0) {
            const unsigned run = unsigned(std::min<uint64_t>(255, left));
            f.put(char(1)).put(char(run));
            left -= run;
        }
    }
    const size_t before = dir.entryCount();

    std::string args = c.args;
    for (auto [key, file] : {std::pair{"{{VXD}}", "good.vxd"}, std::pair{"{{BAD}}", "bad.vxd"}}) {
        const auto pos = args.find(key);
        if (pos != std::string::npos) args.replace(pos, std::string(key).size(), file);
    }
    const RunResult r = runTool(args, dir);
    EXPECT_EQ(r.exitCode, c.exitCode) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << "expected '" << c.message << "' in:\n" << r.output;
    if (c.exitCode != 0) {
        EXPECT_EQ(dir.entryCount(), before) << "a failed run must leave no file behind";
    }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, CliBadInput, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& p) { return std::string(p.param.name); });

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
    EXPECT_NE(r.output.find("rounded up to that cube"), std::string::npos) << r.output;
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

TEST(Cli, InfoDescribesMeshes)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("tet.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
    const RunResult r = runTool("info tet.obj --json", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["mesh"]["triangles"], 4);
    EXPECT_EQ(j["mesh"]["vertices"], 4);
    EXPECT_EQ(j["mesh"]["closed"], "yes (convert --solid works)");
}

TEST(Cli, DemoProducesImageVolumeAndStatistics)
{
    vdbvox::test::TempDir dir;
    const RunResult r = runTool("demo --res 48 --size 96x54", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const char* f : {"out/demo.png", "out/demo.vxd", "out/demo-stats.json"})
        EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;
    EXPECT_NE(r.output.find("rays_per_second"), std::string::npos) << r.output;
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

// Image files go through a plugin loaded on demand (core/src/image_codec.h):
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

#if !defined(_WIN32)
namespace {

/// Files in `dir` whose names mark them as our temporary siblings.
std::vector<std::string> temporaryFiles(const vdbvox::test::TempDir& dir)
{
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
    return out;
}

std::string contents(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Starts the tool in `dir` with `args`, output to log.txt; returns its pid.
/// `progress` forces the progress bar on, so a test can see the work start.
pid_t spawnTool(const std::vector<std::string>& args, const vdbvox::test::TempDir& dir, bool progress = false)
{
    const pid_t pid = fork();
    if (pid == 0) {
        if (chdir(dir.path().c_str()) != 0) _exit(127);
        if (progress) setenv("VDBVOX_PROGRESS", "always", 1);
        const int fd = open("log.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> argv{const_cast<char*>(VDBVOX_EXE)};
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(VDBVOX_EXE, argv.data());
        _exit(127);
    }
    return pid;
}

int waitExit(pid_t pid)
{
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

} // namespace

// A write that fails part way (the file-size limit here; a full disk alike)
// leaves the previous output as it was and no temporary file.
TEST(CliNoLostData, FailedWriteKeepsTheOldOutput)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("out.vxd")) << "the previous, complete output";
    // SIGXFSZ ignored: write() then fails with EFBIG instead of killing the process.
    const RunResult r = runTool("generate sphere --res 128 -o out.vxd", dir, "trap '' XFSZ; ulimit -f 256;");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("out.vxd"), std::string::npos) << r.output;
    EXPECT_EQ(contents(dir.file("out.vxd")), "the previous, complete output");
    EXPECT_TRUE(temporaryFiles(dir).empty());
}

// Killed outright in the middle of writing (no chance to clean up): the
// output is the old one; only a temporary sibling may remain, never a
// truncated output.
TEST(CliNoLostData, KilledMidWriteNeverTruncatesTheOutput)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("big.vxd")) << "the previous, complete output";
    bool sawWriting = false;
    for (int attempt = 0; attempt < 3 && !sawWriting; ++attempt) {
        const pid_t pid = spawnTool({"generate", "box", "--res", "320", "-o", "big.vxd"}, dir);
        // Kill as soon as the temporary file has data in it.
        for (int i = 0; i < 20000 && !sawWriting; ++i) {
            for (const auto& t : temporaryFiles(dir)) {
                std::error_code ec;
                if (std::filesystem::file_size(t, ec) > 0 && !ec) sawWriting = true;
            }
            if (!sawWriting) usleep(500);
            int status = 0;
            if (!sawWriting && waitpid(pid, &status, WNOHANG) == pid) break; // finished first
        }
        kill(pid, SIGKILL);
        waitExit(pid);
        if (!sawWriting) std::ofstream(dir.file("big.vxd")) << "the previous, complete output"; // it won the race
    }
    ASSERT_TRUE(sawWriting) << "the write was never caught in progress";
    EXPECT_EQ(contents(dir.file("big.vxd")), "the previous, complete output");
}

// Ctrl-C during long work: the tool stops at its next check, removes its
// temporary files, keeps the old output and exits with 130.
TEST(CliNoLostData, InterruptStopsCleanlyWithExitCode130)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("n.mxo")) << "the previous, complete output";
    const pid_t pid =
        spawnTool({"generate", "noise", "--res", "512", "--param", "octaves=8", "-o", "n.mxo"}, dir, true);
    // Interrupt once the generation has visibly started (its handler is installed by then).
    for (int i = 0; i < 4000 && contents(dir.file("log.txt")).find("generating [") == std::string::npos; ++i)
        usleep(5000);
    kill(pid, SIGINT);
    const int code = waitExit(pid);
    const std::string log = contents(dir.file("log.txt"));
    ASSERT_EQ(code, 130) << log;
    EXPECT_NE(log.find("interrupted while generating"), std::string::npos) << log;
    EXPECT_EQ(contents(dir.file("n.mxo")), "the previous, complete output");
    EXPECT_TRUE(temporaryFiles(dir).empty());
}
#endif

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

// Cameras that cannot show the volume still render (background), and say so.
TEST(Cli, CameraInsideOrFacingAwayIsReported)
{
    vdbvox::test::TempDir dir;
    ASSERT_EQ(runTool("generate sphere --res 16 -o s.vxd", dir).exitCode, 0);
    const RunResult inside = runTool("render s.vxd -o in.png --camera 0,0,0 --look-at 1,0,0 --size 32x32", dir);
    EXPECT_EQ(inside.exitCode, 0) << inside.output;
    EXPECT_NE(inside.output.find("inside the volume's bounds"), std::string::npos) << inside.output;
    const RunResult away = runTool("render s.vxd -o away.png --camera 5,0,0 --look-at 10,0,0 --size 32x32", dir);
    EXPECT_EQ(away.exitCode, 0) << away.output;
    EXPECT_NE(away.output.find("the camera faces away from the volume"), std::string::npos) << away.output;
    const vdbvox::Image img = vdbvox::Image::read(dir.file("away.png"));
    for (const auto& p : img.pixels()) ASSERT_EQ(p.w, 0.0f) << "background only";
    const RunResult normal = runTool("render s.vxd -o n.png --size 32x32", dir);
    EXPECT_EQ(normal.output.find("camera_placement"), std::string::npos);
    EXPECT_EQ(normal.output.find("faces away"), std::string::npos);
}
