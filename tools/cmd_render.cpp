// cmd_render.cpp — `vdbvox render`: load a voxel file, optionally move it into
// another backend, ray-cast it and write the image.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "render_options.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"
#include "vdbvox/base/memory_budget.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/render/heatmap.h"
#include "vdbvox/base/stopwatch.h"

#include <nlohmann/json.hpp>

#include <memory>

namespace vdbvox::cli {

namespace {

struct RenderOptions {
    std::string input;
    std::string output;
    std::string backend;
    std::string device = "cpu";
    std::string statsJson;
    std::string lod; ///< "" (full detail), "auto" or a depth
    std::string heatmap;
    bool noClobber = false;
    bool allowEmpty = false; ///< write an image that shows only the background
    std::string maxMemory;
    OpenOptions openOptions;
    ViewOptions view;
};

/// requireSomethingShown() unless --allow-empty, before anything is written.
void refuseEmptyImage(const Image& image, const RenderOptions& o, const Statistics& notes)
{
    if (!o.allowEmpty)
        requireSomethingShown(image, o.view, notes, o.output, " or pass --allow-empty to write it anyway");
}

/// --backend mesh: the polygon baseline through Embree.
void renderMesh(const RenderOptions& o)
{
    if (!isMeshFile(o.input))
        throw UsageError("--backend mesh renders a polygon mesh (.obj .ply .off .stl); '" + o.input +
                         "' is a voxel file");
    if (o.backend != "mesh")
        throw UsageError(o.input +
                         " is a mesh: render it with --backend mesh, or voxelize it first with vdbvox convert");
    if (o.device != "cpu") throw UsageError("--backend mesh runs on the CPU (Embree); drop --device " + o.device);
    if (!o.lod.empty()) throw UsageError("--lod needs the octree backend");
    if (!o.heatmap.empty()) throw UsageError("--heatmap is for voxel backends (it counts traversal steps)");
    if (!o.statsJson.empty()) checkWritable(o.statsJson);
    Stopwatch total, sw;
    const Mesh mesh = loadMesh(o.input);
    Statistics stages;
    stages.add("load_ms", sw.milliseconds());
    Statistics notes;
    double buildMs = 0.0;
    const RenderResult result = renderMeshBaseline(mesh, o.input, o.view, notes, buildMs);
    stages.add("build_ms", buildMs);
    stages.add("render_ms", result.renderMilliseconds);
    refuseEmptyImage(result.image, o, notes);
    sw.restart();
    result.image.write(o.output);
    stages.add("write_ms", sw.milliseconds());
    stages.add("total_ms", total.milliseconds());
    Statistics meshStats;
    meshStats.add("backend", "mesh");
    meshStats.add("triangles", uint64_t(mesh.triangles.size()));
    meshStats.add("vertices", uint64_t(mesh.positions.size()));
    Statistics renderStats = result.statistics();
    renderStats.append(notes);
    printStatistics("mesh " + o.input, meshStats);
    printStatistics("render -> " + o.output, renderStats);
    printStatistics("timing", stages);
    if (!o.statsJson.empty())
        writeJsonFile(o.statsJson, nlohmann::json{{"command", "render"},
                                                  {"input", o.input},
                                                  {"output", o.output},
                                                  {"volume", toJson(meshStats)},
                                                  {"render", toJson(renderStats)},
                                                  {"stages", toJson(stages)},
                                                  {"machine", machineJson()}});
}

void runRender(const CLI::App& cmd, const RenderOptions& o)
{
    const bool mesh = o.backend == "mesh" || isMeshFile(o.input);
    checkFlags(cmd,
               (mesh ? 0u : inputFacets(o.input) | kVoxelRender) |
                   renderFacets(o.view.mode, o.view.shadows, !o.view.rotation.empty()),
               "rendering " + describeInput(o.input) + (mesh ? " with the mesh baseline" : "") + " in --mode " +
                   o.view.mode);
    Stopwatch total;
    if (o.device != "cpu" && o.device != "cuda")
        throw UsageError("unknown --device '" + o.device + "' (known: cpu, cuda)");
    if (o.device == "cuda") requireCudaDevice(); // before the load, not after it
    // Validate everything cheap before the expensive load.
    Image::checkWritablePath(o.output);
    for (const std::string& out : {o.output, o.heatmap, o.statsJson}) refuseToClobber(o.noClobber, out);
    // The frame buffer (and the step image for --heatmap) before anything is loaded.
    int width = 0, height = 0;
    parseImageSize(o.view.size, width, height);
    const MemoryBudget budget = memoryBudget(o.maxMemory);
    // --spp N renders the frame N times larger first (supersample.h).
    const uint64_t frames = o.view.spp > 1 ? uint64_t(o.view.spp) + 1 : 1;
    budget.require(uint64_t(width) * uint64_t(height) * (sizeof(Vec4) + (o.heatmap.empty() ? 0 : 4)) * frames,
                   detail::concat("a ", width, "x", height, " image", frames > 1 ? " and its supersampled frame" : ""));
    requireInputFile(o.input);
    if (mesh) {
        renderMesh(o);
        return;
    }
    if (!o.heatmap.empty()) Image::checkWritablePath(o.heatmap);
    const BackendEntry* target = o.backend.empty() ? nullptr : &BackendRegistry::global().require(o.backend);
    if (!o.statsJson.empty()) checkWritable(o.statsJson);

    Stopwatch sw;
    // --normals stored on a .vdb level set shades with its SDF gradient.
    OpenOptions open = o.openOptions;
    open.levelSetNormals = o.view.normals == "stored";
    std::unique_ptr<Volume> volume = BackendRegistry::global().open(o.input, open);
    Statistics stages;
    stages.add("load_ms", sw.milliseconds());
    if (target && target->name != volume->backendName()) {
        budget.require(target->estimateBytes(volume->extent(), volume->activeVoxelCount()),
                       "converting to the " + target->name + " backend");
        sw.restart();
        volume = convertVolume(*volume, *target);
        stages.add("build_ms", sw.milliseconds());
    }

    Statistics notes;
    const RenderResult result = renderVolume(
        *volume, o.view, RenderTarget{o.device, o.lod.empty() ? -1 : parseLodOption(o.lod), !o.heatmap.empty()}, notes);
    stages.add("render_ms", result.renderMilliseconds);
    volume->requireSourceIntact(); // a mapped input truncated while rendering: no picture of zeros
    refuseEmptyImage(result.image, o, notes);
    sw.restart();
    result.image.write(o.output);
    if (!o.heatmap.empty()) {
        stepHeatmap(result).write(o.heatmap);
        notes.add("heatmap_max_steps", int64_t(result.maxSteps));
    }
    stages.add("write_ms", sw.milliseconds());
    stages.add("total_ms", total.milliseconds());

    Statistics renderStats = result.statistics();
    renderStats.append(notes);
    printStatistics("volume " + o.input, volume->statistics());
    printStatistics("render -> " + o.output, renderStats);
    printStatistics("timing", stages);
    if (!o.statsJson.empty()) {
        nlohmann::json j{{"command", "render"},
                         {"input", o.input},
                         {"output", o.output},
                         {"volume", toJson(volume->statistics())},
                         {"render", toJson(renderStats)},
                         {"stages", toJson(stages)},
                         {"machine", machineJson()}};
        writeJsonFile(o.statsJson, j);
    }
}

} // namespace

void addRenderCommand(CLI::App& app)
{
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "ray-cast a voxel file into an image (PNG, EXR, TIFF, JPEG)");
    cmd->add_option(
           "input", o->input,
           "voxel file (.vxd .mxo .svdag .vdb .nvdb .binvox .vox), or a mesh (.obj .ply .off .stl) with --backend mesh")
        ->required();
    cmd->add_option("-o,--output", o->output, "image file; the extension picks the format")->required();
    cmd->add_option("--backend", o->backend,
                    "render from this backend (converted into it if needed); 'mesh' ray-traces a polygon mesh "
                    "with Embree, the baseline");
    cmd->add_option("--device", o->device, "cpu or cuda (default cpu)");
    cmd->add_option("--stats-json", o->statsJson, "write timings, memory and ray statistics as JSON");
    cmd->add_option("--heatmap", o->heatmap,
                    "also write the per-pixel traversal cost (steps, black = none, white = the frame's maximum)");
    cmd->add_option("--lod", o->lod,
                    "octree only: render at this tree depth (0 = root cell) without rebuilding; cells below it "
                    "show their children's average colour.  auto: the coarsest depth whose cells still cover at "
                    "most a pixel where the volume is nearest the camera");
    addViewOptions(*cmd, o->view);
    addInputOptions(*cmd, o->openOptions);
    cmd->add_flag("--allow-empty", o->allowEmpty,
                  "write the image even when every pixel is the background (by default such a render fails "
                  "and writes nothing)");
    addNoClobberOption(*cmd, o->noClobber);
    addMemoryOption(*cmd, o->maxMemory);
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag : {"input", "--output", "--backend", "--device", "--stats-json", "--allow-empty"})
        rules.always(flag);
    rules.when("--heatmap", kVoxelRender, "voxel renders (it counts traversal steps)");
    rules.when("--lod", kVoxelRender, "voxel renders from the octree backend");
    cmd->callback([cmd, o] { runRender(*cmd, *o); });
}

} // namespace vdbvox::cli
