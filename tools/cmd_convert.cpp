// cmd_convert.cpp — `vdbvox convert IN OUT`: move voxels between backends and
// file formats (.vxd, .mxo, .vdb, and .nvdb for the NanoVDB grid).  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "mesh_input.h"
#include "flag_rules.h"
#include "volume_output.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_export.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/vdb/vdb_mesh.h"
#include "vdbvox/vdb/vdb_volume.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/solid_voxelizer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace vdbvox::cli {

namespace {

struct ConvertOptions {
    std::string input;
    std::string output;
    std::string backend;
    std::string statsJson;
    OpenOptions openOptions;
    MeshVoxelizeOptions mesh; ///< mesh input: the grid and the voxelization
    bool noClobber = false;
    int smooth = -1; ///< mesh output: isosurface blur width; -1 = blocky faces
    double adaptivity = 0.0;
    int lod = -1; ///< mesh output from an octree: its nodes at this depth as cubes
};

/// Voxels to polygons (OBJ or PLY): exposed cube faces, an isosurface, or
/// octree node cubes.  A mesh input is voxelized first (the convert options
/// of a mesh input apply), so `convert bunny.off cubes.obj --res 64` is one step.
void exportMesh(const ConvertOptions& o, const BackendEntry& target, Statistics& stages)
{
    if (o.smooth >= 0 && o.lod >= 0) throw UsageError("--smooth and --lod are different exports: choose one");
    Stopwatch sw;
    std::unique_ptr<Volume> volume;
    if (isMeshFile(o.input)) {
        volume = voxelizeMeshFile(o.input, o.mesh,
                                  o.lod >= 0 ? BackendRegistry::global().require(OctreeVolume::kName) : target, stages);
    } else {
        volume = BackendRegistry::global().open(o.input, o.openOptions);
        stages.add("load_ms", sw.milliseconds());
    }
    memoryBudget(o.mesh.maxMemory).require(volume->activeVoxelCount() * 200, "meshing " + o.input);
    sw.restart();
    Mesh mesh;
    std::string kind = "cube faces";
    if (o.lod >= 0) {
        const auto* tree = dynamic_cast<const OctreeVolume*>(volume.get());
        if (!tree)
            throw UsageError("--lod exports octree nodes: the input must be an .mxo (or convert it to one first)");
        if (o.lod > tree->depth())
            throw UsageError(detail::concat("--lod ", o.lod, " is deeper than the tree (depth ", tree->depth(), ")"));
        mesh = cellCubesMesh(*volume, tree->extent().min, tree->depth() - o.lod);
        kind = detail::concat("octree nodes at depth ", o.lod);
    } else if (o.smooth >= 0) {
        mesh = isosurfaceMesh(*volume, o.smooth, o.adaptivity);
        kind = detail::concat("isosurface (blur ", o.smooth, ")");
    } else {
        mesh = blockyMesh(*volume);
    }
    stages.add("mesh_ms", sw.milliseconds());
    if (mesh.triangles.empty())
        throw Error(o.output + ": the " + kind + " of " + o.input + " has no triangles (" +
                    (volume->activeVoxelCount() == 0
                         ? std::string("the volume holds no voxels")
                         : detail::concat(volume->activeVoxelCount(), " voxels gave none")) +
                    "); nothing was written");
    volume->requireSourceIntact();
    sw.restart();
    writeMesh(mesh, o.output);
    stages.add("save_ms", sw.milliseconds());
    Statistics m;
    m.add("mesh", kind);
    m.add("vertices", uint64_t(mesh.positions.size()));
    m.add("triangles", uint64_t(mesh.triangles.size()));
    m.add("source_voxels", volume->activeVoxelCount());
    printStatistics("converted " + o.input + " -> " + o.output, m);
    if (!o.statsJson.empty())
        writeJsonFile(o.statsJson, nlohmann::json{{"command", "convert"},
                                                  {"input", o.input},
                                                  {"output", o.output},
                                                  {"mesh", toJson(m)},
                                                  {"stages", toJson(stages)},
                                                  {"machine", machineJson()}});
}

void runConvert(const CLI::App& cmd, const ConvertOptions& o)
{
    Stopwatch total;
    const bool toMesh = isWritableMeshFile(o.output);
    checkFlags(cmd, inputFacets(o.input) | (toMesh ? kMeshOutput | (o.smooth >= 0 ? kSmoothOutput : 0u) : kVoxelOutput),
               "converting " + describeInput(o.input) + " to " + (toMesh ? "a mesh" : "a voxel file"));
    const ThreadLimit threads(o.mesh.threads);
    // A mesh voxelized on its way to a cube mesh is held sparse (the octree),
    // whatever its resolution.
    const BackendEntry& target =
        toMesh ? BackendRegistry::global().require(o.backend.empty() ? std::string(OctreeVolume::kName) : o.backend)
               : outputBackend(o.output, o.backend);
    requireOutputFile(o.output);
    refuseToClobber(o.noClobber, o.output);
    refuseToClobber(o.noClobber, o.statsJson);
    requireInputFile(o.input);
    std::error_code ec;
    if (std::filesystem::exists(o.output, ec) && std::filesystem::equivalent(o.input, o.output, ec))
        throw UsageError("input and output are the same file");

    Stopwatch sw;
    Statistics stages;
    if (isWritableMeshFile(o.output)) {
        exportMesh(o, target, stages);
        stages.add("total_ms", total.milliseconds());
        printStatistics("timing", stages);
        return;
    }
    std::unique_ptr<Volume> volume;
    if (isMeshFile(o.input)) {
        volume = voxelizeMeshFile(o.input, o.mesh, target, stages);
    } else {
        // --store-normals on a .vdb level set keeps its SDF gradient.
        OpenOptions open = o.openOptions;
        open.levelSetNormals = o.mesh.storeNormals;
        volume = BackendRegistry::global().open(o.input, open);
        stages.add("load_ms", sw.milliseconds());
    }
    if (auto converted = convertForOutput(*volume, target, memoryBudget(o.mesh.maxMemory), stages))
        volume = std::move(converted);
    writeVolumeFile(*volume, target, o.output, stages); // a mapped .mxo checks itself before its commit
    stages.add("total_ms", total.milliseconds());
    printStatistics("converted " + o.input + " -> " + o.output, volume->statistics());
    printStatistics("timing", stages);
    if (!o.statsJson.empty())
        writeJsonFile(o.statsJson, nlohmann::json{{"command", "convert"},
                                                  {"input", o.input},
                                                  {"output", o.output},
                                                  {"volume", toJson(volume->statistics())},
                                                  {"stages", toJson(stages)},
                                                  {"machine", machineJson()}});
}

} // namespace

void addConvertCommand(CLI::App& app)
{
    auto o = std::make_shared<ConvertOptions>();
    CLI::App* cmd = app.add_subcommand(
        "convert",
        "voxelize a mesh (.obj .ply .off .stl: conservative surface; --solid fills it) or a point cloud "
        "(.ply .xyz .pts), convert voxels between "
        "backends and formats (.vxd .mxo .svdag .vdb .nvdb .binvox .vox), or export voxels as a mesh (.obj .ply)");
    cmd->add_option("input", o->input, "mesh or voxel file to read")->required();
    cmd->add_option("output", o->output, "file to write; its extension picks the backend unless --backend is given")
        ->required();
    cmd->add_option("--backend", o->backend, "target backend (dense, octree, dag, vdb)");
    cmd->add_option("--res", o->mesh.res,
                    "mesh input: the grid's voxels along the mesh's longest axis, the padding included (default 256; "
                    ".binvox output is the N^3 cube)");
    cmd->add_option("--voxel-size", o->mesh.voxelSize, "mesh input: voxel edge in mesh units (instead of --res)");
    cmd->add_option("--padding", o->mesh.padding,
                    "mesh input: empty voxels on every side of the mesh, inside the --res voxels (default 1)");
    cmd->add_option("--threads", o->mesh.threads, "worker threads (default: all)");
    cmd->add_option("--solid", o->mesh.solid,
                    "mesh input: fill the inside.  auto (the default): exact parity on closed, consistently oriented "
                    "meshes, the generalized winding number (inside where w >= 0.5, after orientation repair) on "
                    "open, cracked, non-manifold or flipped ones; exact: parity only, refusing meshes with holes; "
                    "winding: the winding number on any mesh.  Point clouds need normals")
        ->expected(0, 1)
        ->default_str("auto")
        ->check(CLI::IsMember({"auto", "exact", "winding"}));
    cmd->add_flag("--thin", o->mesh.thin,
                  "mesh input: thin 6-separating surface (about one voxel thick) instead of the conservative "
                  "26-separating one");
    cmd->add_flag("--stream", o->mesh.stream,
                  "mesh input: build .mxo/.svdag chunk by chunk (surfaces: cubes of 1024^3 in Morton order; "
                  "solids: cubes of 128^3 from the fill's runs; chosen by itself for big ones), other backends "
                  "slab by slab (slower; chosen by itself when one pass would not fit --max-memory); the same "
                  "result, less memory");
    cmd->add_flag("--store-normals", o->mesh.storeNormals,
                  "mesh or .vdb level set input: keep each surface voxel's normal (its triangles weighted by "
                  "their area inside it, with their contour: the slab they fill, which rays that miss it pass; "
                  "or the level set's SDF gradient; 16-bit octahedral) so renders shade and outline like the "
                  "surface (--normals stored, the default when present)");
    cmd->add_option("--stats-json", o->statsJson, "write timings and statistics as JSON");
    cmd->add_option("--smooth", o->smooth,
                    "mesh output: a smooth isosurface (OpenVDB volumeToMesh) after a blur of this many voxels "
                    "(0 = none, 1 is a good start) instead of the cube faces")
        ->expected(0, 1)
        ->default_str("1");
    cmd->add_option("--adaptivity", o->adaptivity,
                    "mesh output with --smooth: 0..1, merge flat regions into fewer polygons");
    cmd->add_option("--lod", o->lod,
                    "mesh output from an .mxo: the octree's nodes at this depth as cubes (0 = the root)");
    addInputOptions(*cmd, o->openOptions);
    addMemoryOption(*cmd, o->mesh.maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    FlagRules& rules = flagRules(*cmd);
    const std::string meshInput = "mesh or point cloud input (.obj .ply .off .stl .xyz .pts)";
    for (const char* flag : {"input", "output", "--stats-json"}) rules.always(flag);
    rules.when("--backend", kMeshInput | kVoxelOutput,
               "voxel output, or the voxels of a mesh input (a voxel file becomes a mesh as it is stored)");
    rules.when("--res", kMeshInput, meshInput).range(1, 1 << 16);
    rules.when("--voxel-size", kMeshInput, meshInput).atLeast(0.0, true);
    rules.when("--padding", kMeshInput, meshInput).range(0, 64);
    rules.when("--solid", kMeshInput, meshInput);
    rules.when("--thin", kMeshInput, meshInput);
    rules.when("--stream", kMeshInput, "triangle mesh input");
    rules.when("--store-normals", kMeshInput | kVdbInput,
               "triangle mesh or .vdb level set input (other voxel files keep the normals they have)");
    rules.always("--threads").atLeast(0).meaning("0 = every core");
    rules.when("--smooth", kMeshOutput, "mesh output (.obj .ply)").range(0, 32);
    rules.when("--adaptivity", kSmoothOutput, "mesh output with --smooth").range(0.0, 1.0);
    rules.when("--lod", kMeshOutput, "mesh output (.obj .ply) from an octree").atLeast(0);
    cmd->callback([cmd, o] { runConvert(*cmd, *o); });
}

} // namespace vdbvox::cli
