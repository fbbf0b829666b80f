// test_cli_bad_input.cpp — bad input to every subcommand: the exit code, a
// message naming what is wrong, and no output file left behind.
#include "cli/cli_runner.h"
#include "test_util.h"

#include "vdbvox/volume/dense_volume.h"

#include <filesystem>
#include <fstream>
#include <string>

using vdbvox::test::RunResult;
using vdbvox::test::runTool;

namespace {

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
    {"OverMemoryLimit", "generate sphere -o s.vxd --res 128 --max-memory 1M", 1,
     "s.vxd: a 128^3 dense volume would need"},
    {"BadMemoryLimit", "generate sphere -o s.vxd --max-memory lots", 2, "not a size"},
    {"UnknownShape", "generate teapot -o s.vxd", 2, "unknown shape 'teapot'"},
    {"UnknownParameter", "generate sphere -o s.vxd --param height=1", 2, "valid: center, radius"},
    {"NoBackendForExtension", "generate sphere -o s.unknown", 2, "--backend"},
    {"GenerateFolderMissing", "generate sphere -o nowhere/s.vxd --res 8", 1, "does not exist"},
    {"InfoNotAVoxelFile", "info log-free.txt", 1,
     "log-free.txt: not a format vdbvox reads, expected a voxel file (.vxd"},
    {"InputIsAFolder", "info folder.vxd", 1,
     "folder.vxd: is a folder, expected a voxel file (.vxd .binvox .vox .mxo .svdag .vdb .nvdb) or a mesh (.obj .ply "
     ".off "
     ".stl .xyz .pts)"},
    {"ConvertInputIsAFolder", "convert folder.obj x.mxo", 1, "folder.obj: is a folder, expected a voxel file"},
    {"ConvertNvdbNeedsVdb", "convert {{VXD}} x.nvdb --backend octree", 2, ".nvdb files hold NanoVDB"},
    {"ConvertSameFile", "convert {{VXD}} ./good.vxd", 2, "same file"},
    {"ConvertExtensionMismatch", "convert {{VXD}} x.mxo --backend vdb", 2, "belongs to the 'octree' backend"},
    {"ConvertMissingInput", "convert nothing.vdb x.mxo", 1, "nothing.vdb: no such file"},
    // A fuzzed torus whose damaged size fields made OpenVDB take 5 GB and
    // 12 s (23 KB files up to 11 GB): the reading child's memory cap refuses
    // it within about a second.
    {"VdbDamagedSizeField", "info \"" VDBVOX_SOURCE_DIR "/tests/data/fuzz/vdb/huge-allocation.vdb\"", 1,
     "huge-allocation.vdb: cannot read the .vdb (reading it needed more than 1.00 GiB for a file of 20.5 KiB"},
    {"MeshBackendOnVoxels", "render {{VXD}} -o a.png --backend mesh", 2, "renders a polygon mesh"},
    {"MeshWithoutMeshBackend", "render m.obj -o a.png", 2, "render it with --backend mesh"},
    {"SolidNeedsAMesh", "convert {{VXD}} x.mxo --solid", 2, "--solid applies to mesh or point cloud input"},
    {"ThinAndSolid", "convert m.obj x.mxo --thin --solid", 2, "--thin is a surface mode"},
    {"SolidOpenMesh", "convert open.obj x.mxo --solid=exact", 1,
     "open.obj: the mesh does not bound a volume (3 boundary edges (e.g. the edges (0,0,0)-(1,0,0), (0,0,0)-(0,1,0), "
     "(1,0,0)-(0,1,0))"},
    {"SolidOfAFlatTriangle", "convert open.obj x.mxo --solid", 1,
     "open.obj: the solid at 256x256x3 is empty: the surface encloses no voxel centre"},
    {"SolidOfZeroAreaTriangles", "convert line.obj x.mxo --solid", 1,
     "line.obj: every triangle has zero area (its corners lie on one line)"},
    {"SolidUnknownMethod", "convert m.obj x.mxo --solid=maybe", 2, "--solid: maybe not in {auto,exact,winding}"},
    {"UnknownNormals", "render {{VXD}} -o a.png --normals bumpy", 2,
     "--normals must be 'stored', 'face' or 'gradient'"},
    {"StoredNormalsMissing", "render {{VXD}} -o a.png --normals stored", 1,
     "--normals stored: the volume has no stored normals (convert or generate it with --store-normals"},
    {"StoreNormalsOnVoxels", "convert {{VXD}} x.mxo --store-normals", 2, "--store-normals"},
    {"NegativeOrtho", "render {{VXD}} -o a.png --ortho -1", 2, "--ortho must be >= 0 (0 = perspective), got -1"},
    {"SppNotASquare", "render {{VXD}} -o a.png --spp 3", 2, "--spp: samples per pixel must be a square"},
    {"ShadowBlockThree", "render {{VXD}} -o a.png --mode accumulate --shadows --shadow-block 3", 2,
     "--shadow-block must be 1, 2 or 4, got 3"},
    {"ShadowBlockFirstHit", "render {{VXD}} -o a.png --shadow-block 2", 2, "--shadow-block"},
    {"NoClobberRender", "render {{VXD}} -o log-free.txt.png --no-clobber", 1, "--no-clobber refuses"},
    {"NoClobberGenerate", "generate sphere --res 8 -o good.vxd --no-clobber", 1, "good.vxd: already exists"},
    {"NoClobberConvert", "convert {{VXD}} bad.vxd --no-clobber", 1, "bad.vxd: already exists"},
    {"LodNeedsOctree", "render {{VXD}} -o a.png --lod 2", 2, "--lod needs the octree or the dag backend"},
    {"LodTooDeep", "render {{VXD}} -o a.png --backend octree --lod 9", 2, "deeper than the tree"},
    {"LodNotANumber", "render {{VXD}} -o a.png --backend octree --lod fine", 2, "expected auto or a tree depth"},
    {"MeshExportLodNeedsOctree", "convert {{VXD}} x.obj --lod 2", 2, "--lod exports octree nodes"},
    {"EmptyMeshExport", "convert empty.vxd x.obj", 1,
     "x.obj: the cube faces of empty.vxd has no triangles (the volume holds no voxels); nothing was written"},
    {"EmptySmoothExport", "convert empty.vxd x.ply --smooth", 1, "has no triangles"},
    {"GenerateCoversNoVoxel", "generate sphere --param radius=0.001 --res 8 -o s.mxo", 1,
     "s.mxo: sphere covers no voxel centre of the 8^3 grid"},
    {"SparseGenerationOverMemory", "generate sphere --res 256 -o s.mxo --max-memory 24M", 1,
     "s.mxo: the octree volume holds"},
    {"DenseGenerationOverMemory", "generate sphere --res 256 -o s.vxd --max-memory 24M", 1,
     "s.vxd: a 256^3 dense volume would need"},
    {"CollinearMeshGivesNoVoxels", "convert line.obj x.mxo", 1,
     "line.obj: voxelizing at 256x256x256 gave no voxels (every triangle has no area at this voxel size)"},
    {"CollinearMeshWarns", "convert line.obj x.mxo", 1, "line.obj: 1 of 1 triangles have no area"},
    {"CoincidentVertices", "convert point.obj x.mxo", 1, "point.obj: the mesh has no extent"},
    {"GridTooLarge", "convert huge.obj x.mxo --voxel-size 0.01", 1, "huge.obj: the grid would need"},
    {"SmoothNeedsMeshOutput", "convert {{VXD}} x.mxo --smooth 1", 2,
     "--smooth applies to mesh output (.obj .ply), not to converting a voxel file (good.vxd) to a voxel file"},
    // Every flag that changes nothing for the inputs given is refused (flag_rules.h), and out-of-range values too.
    {"ResOnVoxelInput", "convert {{VXD}} x.mxo --res 64", 2,
     "--res applies to mesh or point cloud input (.obj .ply .off .stl .xyz .pts), not to converting a voxel file "
     "(good.vxd) to a voxel file: "
     "drop it"},
    {"VoxelSizeOnVoxelInput", "convert {{VXD}} x.mxo --voxel-size 0.1", 2,
     "--voxel-size applies to mesh or point cloud input"},
    {"PaddingOnVoxelInput", "convert {{VXD}} x.mxo --padding 2", 2, "--padding applies to mesh or point cloud input"},
    {"ThinOnVoxelInput", "convert {{VXD}} x.mxo --thin", 2, "--thin applies to mesh or point cloud input"},
    {"VoxelSizeZero", "convert m.obj x.mxo --voxel-size 0", 2, "--voxel-size must be > 0, got 0"},
    {"PaddingTooLarge", "convert m.obj x.mxo --padding 65", 2, "--padding must be 0..64, got 65"},
    {"ResTooLarge", "convert m.obj x.mxo --res 70000", 2, "--res must be 1..65536, got 70000"},
    {"SmoothNegative", "convert {{VXD}} x.obj --smooth -1", 2, "--smooth must be 0..32, got -1"},
    {"ThreadsNegative", "convert m.obj x.mxo --threads -1", 2, "--threads must be >= 0 (0 = every core), got -1"},
    {"RenderThreadsNegative", "render {{VXD}} -o a.png --threads -1", 2, "--threads must be >= 0"},
    {"GenerateThreadsNegative", "generate sphere --res 8 -o s.vxd --threads -3", 2, "--threads must be >= 0"},
    {"AdaptivityWithoutSmooth", "convert {{VXD}} x.obj --adaptivity 0.5", 2,
     "--adaptivity applies to mesh output with --smooth"},
    {"AdaptivityOutOfRange", "convert {{VXD}} x.obj --smooth 1 --adaptivity 2", 2, "--adaptivity must be 0..1, got 2"},
    {"BackendOnMeshExport", "convert {{VXD}} x.obj --backend vdb", 2, "--backend applies to voxel output"},
    {"LightInMip", "render {{VXD}} -o a.png --mode mip --light 1,1,1", 2,
     "--light applies to shaded images (--mode first, or --mode accumulate with --shadows), not to rendering a voxel "
     "file (good.vxd) in --mode mip"},
    {"AmbientInAverage", "render {{VXD}} -o a.png --mode average --ambient 0.5", 2, "--ambient applies to shaded"},
    {"AmbientOutOfRange", "render {{VXD}} -o a.png --ambient 3", 2, "--ambient must be 0..1, got 3"},
    {"OpacityThresholdInFirst", "render {{VXD}} -o a.png --opacity-threshold 0.5", 2,
     "--opacity-threshold applies to --mode accumulate"},
    {"NormalsInAverage", "render {{VXD}} -o a.png --mode average --normals gradient", 2,
     "--normals applies to --mode first"},
    {"UpWithRotation", "render {{VXD}} -o a.png --rotation 0,0,0 --up 0,0,1", 2, "--up applies to a camera aimed"},
    {"GridOnVoxelFile", "info {{VXD}} --grid density", 2, "--grid applies to .vdb input"},
    {"HeatmapOnMesh", "render m.obj -o a.png --backend mesh --heatmap h.png", 2, "--heatmap applies to voxel renders"},
    {"NoAccelerationOnMesh", "render m.obj -o a.png --backend mesh --no-acceleration", 2,
     "--no-acceleration applies to voxel renders"},
    {"ParamWithShapeSpecs", "generate --shape sphere --param radius=1 -o s.vxd", 2,
     "--param applies to a shape named on the command line"},
    {"PaletteOnVoxelFile", "animate {{VXD}} -o . --frames 1 --palette heat", 2, "--palette applies to procedural"},
    {"AnimateResOnVoxelFile", "animate {{VXD}} -o . --frames 1 --res 8", 2,
     "--res applies to procedural scenes and mesh input, not to animating a voxel file (good.vxd)"},
    {"FpsWithoutGif", "animate sphere -o . --res 8 --frames 1 --no-gif --fps 5", 2, "--fps applies to the GIF"},
    {"FovOutOfRange", "render {{VXD}} -o a.png --fov 180", 2, "--fov must be 0.001..179.999, got 180"},
    {"DemoResTooSmall", "demo --res 4", 2, "--res must be 8..4096, got 4"},
    {"MeshExportCorruptInput", "convert {{BAD}} x.obj", 1, "checksum mismatch"},
    {"RenderImageOverMemory", "render {{VXD}} -o a.png --size 32768x32768 --max-memory 1G", 1,
     "a 32768x32768 image would need 16.0 GiB, more than the memory limit of 1.00 GiB"},
    {"BinvoxRunsOverMemory", "info full.binvox --max-memory 10M", 1,
     "full.binvox: its 16777216 occupied voxels would need"},
    {"InfoBadMemory", "info {{VXD}} --max-memory lots", 2, "not a size"},
    {"NaNVertex", "convert nan.obj x.mxo", 1, "nan.obj:2: y is not finite ('nan')"},
    {"InfiniteStlVertex", "convert inf.stl x.mxo", 1, "inf.stl:4: x is not finite"},
    {"ForgedOffCount", "info forged.off", 1, "forged.off:3: file ends after 1 of 2000000000 vertices"},
    {"OutputIsAFolder", "generate sphere --res 8 -o folder.vxd", 1,
     "folder.vxd: is a folder; name a file in it, whose extension picks the format: a voxel file (.vxd .binvox .vox "
     ".mxo .svdag .vdb .nvdb) or a mesh (.obj .ply)"},
    {"ConvertOutputIsAFolder", "convert m.obj folder.vxd", 1, "folder.vxd: is a folder; name a file in it"},
    {"ImageOutputIsAFolder", "render {{VXD}} -o folder.png", 1, "folder.png: is a folder"},
    {"MeshOutputIsAFolder", "convert {{VXD}} folder.obj", 1, "folder.obj: is a folder"},
    {"RenderHelpListsNvdb", "render --help", 0, ".vdb .nvdb .binvox .vox"},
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
    {"AnimateFolderCannotBeCreated", "animate sphere -o log-free.txt/frames --frames 2 --res 8", 1,
     "log-free.txt/frames: cannot create the output folder"},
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
    std::ofstream(dir.file("line.obj")) << "v 0 0 0\nv 1e30 1e30 1e30\nv 2e30 2e30 2e30\nf 1 2 3\n";
    std::ofstream(dir.file("point.obj")) << "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n";
    std::ofstream(dir.file("huge.obj")) << "v 0 0 0\nv 1e30 0 0\nv 0 1e30 0\nf 1 2 3\n";
    vdbvox::DenseVolume(vdbvox::CoordBBox::fromDim(4, 4, 4), vdbvox::Transform(0.5, vdbvox::DVec3(-1.0)))
        .save(dir.file("empty.vxd"));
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
        // One prefix for every failure, usage errors and unknown commands included.
        EXPECT_EQ(r.output.rfind("vdbvox: error: ", 0) == 0 || r.output.find("\nvdbvox: error: ") != std::string::npos,
                  true)
            << r.output;
    }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, CliBadInput, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& p) { return std::string(p.param.name); });
