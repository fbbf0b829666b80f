// cmd_animate.cpp — `vdbvox animate` (SPEC use case 12): a procedural scene,
// a voxel file or a voxelized mesh in a backend, then N frames, each preceded
// by a voxel edit through the backend's own edit operations and optionally a
// camera turn; numbered frames, an animated GIF and per-frame statistics
// (edit, view, render time, memory).  The per-backend edit cost is the
// measurement.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "mesh_input.h"
#include "render_options.h"
#include "scene_options.h"

#include "vdbvox/procedural/animation.h"
#include "vdbvox/base/binary_io.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/volume/volume.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/mesh/mesh_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace vdbvox::cli {

namespace {

struct AnimateOptions {
    SceneOptions scene;
    ViewOptions view;
    std::string outputDir;
    std::string prefix = "frame";
    std::string format = "png";
    std::string backend = "octree";
    std::string edit = "carve";
    std::string tool = "sphere:radius=0.25";
    std::string from = "-1,0,0";
    std::string to = "1,0,0";
    std::string maxMemory;
    int frames = 24;
    int res = 128;
    int fps = 12;
    double turn = 0.0;
    bool noGif = false;
    bool noClobber = false;
    bool allowEmpty = false; ///< write frames although the first shows only the background
    OpenOptions openOptions;
};

/// Whether the positional names a file (a voxel file or a mesh) rather than a shape.
bool isFileSource(const std::string& name)
{
    std::error_code ec;
    return !name.empty() &&
           (isMeshFile(name) || BackendRegistry::global().byExtension(name) || std::filesystem::exists(name, ec));
}

/// A file's voxels in `backend`, re-framed so that the cube around their
/// bounds is world [-1,1]^3: the tool path (--from, --to) and its size mean
/// the same for a bunny in metres as for the procedural domain.
std::unique_ptr<Volume> loadSource(const AnimateOptions& o, const BackendEntry& backend, Statistics& stages)
{
    const std::string& path = o.scene.shape;
    std::unique_ptr<Volume> volume;
    if (isMeshFile(path)) {
        MeshVoxelizeOptions m;
        m.res = o.res;
        m.threads = o.view.threads;
        m.maxMemory = o.maxMemory;
        volume = voxelizeMeshFile(path, m, backend, stages);
    } else {
        Stopwatch sw;
        volume = BackendRegistry::global().open(path, o.openOptions);
        stages.add("load_ms", sw.milliseconds());
        if (storageBackend(backend).name != volume->backendName()) {
            memoryBudget(o.maxMemory)
                .require(backend.estimateBytes(volume->extent(), volume->activeVoxelCount()),
                         "converting " + path + " to the " + backend.name + " backend");
            volume = convertVolume(*volume, backend);
        }
    }
    if (volume->activeVoxelCount() == 0) throw Error(path + ": the volume holds no voxels: nothing to animate");
    volume->setTransform(unitCubeTransform(volume->transform(), volume->worldBounds()));
    return volume;
}

constexpr int kMaxFrames = 100000;

std::string framePath(const AnimateOptions& o, int frame)
{
    char name[64];
    std::snprintf(name, sizeof name, "_%04d.", frame);
    return (std::filesystem::path(o.outputDir) / (o.prefix + name + o.format)).string();
}

void runAnimate(const CLI::App& cmd, const AnimateOptions& o)
{
    const bool fromFile = isFileSource(o.scene.shape);
    checkFlags(cmd,
               (fromFile ? inputFacets(o.scene.shape) : kProcedural | (o.scene.shape.empty() ? 0u : kNamedShape)) |
                   kVoxelRender | (o.noGif ? 0u : kGif) |
                   renderFacets(o.view.mode, o.view.shadows, !o.view.rotation.empty()),
               "animating " + (fromFile ? describeInput(o.scene.shape) : o.scene.label()));
    Stopwatch total;
    if (o.prefix.empty() || o.prefix.find('/') != std::string::npos)
        throw UsageError("--prefix is a file name prefix without '/'");
    std::error_code ec;
    if (fromFile) requireInputFile(o.scene.shape);
    std::filesystem::create_directories(o.outputDir, ec);
    if (ec || !std::filesystem::is_directory(o.outputDir, ec))
        throw Error(o.outputDir + ": cannot create the output folder" + (ec ? " (" + ec.message() + ")" : ""));
    const std::string gifPath = (std::filesystem::path(o.outputDir) / (o.prefix + ".gif")).string();
    const std::string statsPath = (std::filesystem::path(o.outputDir) / (o.prefix + "-stats.json")).string();
    Image::checkWritablePath(framePath(o, 0));
    for (int f = 0; f < o.frames; ++f) refuseToClobber(o.noClobber, framePath(o, f));
    if (!o.noGif) refuseToClobber(o.noClobber, gifPath);
    refuseToClobber(o.noClobber, statsPath);

    AnimationEdit edit;
    edit.kind = parseEditKind(o.edit);
    edit.from = parseVec3(o.from, "--from");
    edit.to = parseVec3(o.to, "--to");
    if (edit.kind != EditKind::None) {
        Colouring toolColour;
        toolColour.colour = Rgba8(70, 130, 230, 255);
        edit.tool = parseShapeSpecs({o.tool}, toolColour);
    }
    const BackendEntry& backend = BackendRegistry::global().require(o.backend);
    const Transform xform(2.0 / o.res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(o.res, o.res, o.res);
    if (!fromFile)
        memoryBudget(o.maxMemory)
            .require(backend.estimateBytes(extent, uint64_t(extent.volume())),
                     detail::concat("a ", o.res, "^3 ", backend.name, " volume at its fullest"));

    // The camera frames the generation domain, not the voxels, so it holds
    // still while the edits change the bounds.
    Statistics notes;
    ViewOptions view = o.view;
    const DVec3 lo(-1.0), hi(1.0);
    const double baseOrbit = view.orbit;
    RenderSettings settings = makeRenderSettings(view, lo, hi, notes);
    int width = 0, height = 0;
    parseImageSize(view.size, width, height);

    Stopwatch sw;
    Statistics loadStages;
    std::unique_ptr<Volume> volume;
    if (fromFile) {
        volume = loadSource(o, backend, loadStages);
    } else {
        const Scene scene = buildScene(o.scene);
        volume = storageBackend(backend).create(extent, xform);
        generateInto(*volume, *scene.root, view.threads);
    }
    volume->activeVoxelCount();
    const double buildMs = sw.milliseconds();

    std::unique_ptr<AnimatedGifWriter> gif;
    if (!o.noGif) gif = std::make_unique<AnimatedGifWriter>(gifPath, width, height, o.fps);
    nlohmann::json frames = nlohmann::json::array();
    std::printf("%6s %10s %10s %10s %10s %14s %12s\n", "frame", "edit_ms", "view_ms", "render_ms", "voxels",
                "memory_bytes", "written");
    double editSum = 0.0, renderSum = 0.0, viewSum = 0.0;
    Progress progress("animating", uint64_t(o.frames));
    for (int f = 0; f < o.frames; ++f) {
        progress.advance(0); // polls Ctrl-C between frames
        const EditStats es = applyAnimationEdit(*volume, edit, f, o.frames, view.threads);
        if (o.turn != 0.0) {
            view.orbit = baseOrbit + o.turn * (o.frames > 1 ? double(f) / double(o.frames) : 0.0);
            Statistics ignored;
            settings = makeRenderSettings(view, lo, hi, ignored);
        }
        sw.restart();
        const VolumeView v = volume->view(); // the renderable form (e.g. NanoVDB) rebuilt after the edit
        const double viewMs = sw.milliseconds();
        const RenderResult r = CpuRenderer().render(v, volume->transform(), settings);
        volume->requireSourceIntact(); // a mapped source shrunk under the first frame's render
        // A first frame that shows nothing is a camera beside the scene: fail
        // before any frame is written.  (Later frames may show nothing by
        // design: an edit can carve everything away.)
        if (f == 0 && !o.allowEmpty)
            requireSomethingShown(r.image, view, notes, framePath(o, 0),
                                  " or pass --allow-empty to write the frames anyway");
        r.image.write(framePath(o, f));
        if (gif) gif->add(r.image);
        const uint64_t voxels = volume->activeVoxelCount();
        const uint64_t memory = volume->memoryBytes();
        std::printf("%6d %10.3f %10.3f %10.3f %10llu %14llu %12llu\n", f, es.milliseconds, viewMs, r.renderMilliseconds,
                    static_cast<unsigned long long>(voxels), static_cast<unsigned long long>(memory),
                    static_cast<unsigned long long>(es.voxelsWritten));
        frames.push_back({{"frame", f},
                          {"file", framePath(o, f)},
                          {"edit_ms", es.milliseconds},
                          {"view_ms", viewMs},
                          {"render_ms", r.renderMilliseconds},
                          {"active_voxels", voxels},
                          {"memory_bytes", memory},
                          {"voxels_written", es.voxelsWritten}});
        editSum += es.milliseconds;
        viewSum += viewMs;
        renderSum += r.renderMilliseconds;
        progress.advance();
    }
    progress.finish();
    if (gif) gif->finish();

    Statistics summary;
    summary.add("backend", backend.name);
    summary.add("edit", editKindName(edit.kind));
    summary.add("frames", o.frames);
    summary.add("build_ms", buildMs);
    summary.add("mean_edit_ms", editSum / o.frames);
    summary.add("mean_view_ms", viewSum / o.frames);
    summary.add("mean_render_ms", renderSum / o.frames);
    summary.add("total_ms", total.milliseconds());
    if (gif) summary.add("gif", gifPath);
    printStatistics("animation -> " + o.outputDir, summary);
    writeJsonFile(statsPath,
                  nlohmann::json{{"command", "animate"},
                                 {"scene", o.scene.label()},
                                 {"resolution", fromFile && !isMeshFile(o.scene.shape) ? nlohmann::json(nullptr)
                                                                                       : nlohmann::json(o.res)},
                                 {"summary", toJson(summary)},
                                 {"frames", frames},
                                 {"volume", toJson(volume->statistics())},
                                 {"machine", machineJson()}});
}

} // namespace

void addAnimateCommand(CLI::App& app)
{
    auto o = std::make_shared<AnimateOptions>();
    CLI::App* cmd = app.add_subcommand(
        "animate", "render frames of a procedural scene, a voxel file or a mesh while a tool shape carves, grows "
                   "or moves through it (numbered frames, an animated GIF, per-frame edit/render statistics)");
    addSceneOptions(*cmd, o->scene, true);
    cmd->get_option("shape")->description(
        "a shape to generate (as for generate), or a voxel file (.vxd .mxo .svdag .vdb .nvdb .binvox .vox) or mesh "
        "(.obj "
        ".ply .off .stl, voxelized at --res) to edit; a file is framed so that the cube around its voxels is "
        "world [-1,1]^3, where --from, --to and the tool's size are measured");
    cmd->add_option("-o,--output-dir", o->outputDir, "folder for the frames, the GIF and the statistics (created)")
        ->required();
    cmd->add_option("--frames", o->frames, "number of frames (default 24)");
    cmd->add_option("--res", o->res,
                    "procedural scenes: grid resolution per axis over world [-1,1]^3; meshes: voxels along the "
                    "longest axis (default 128)");
    cmd->add_option("--backend", o->backend,
                    "backend whose edits are measured: dense, octree, dag, vdb (default octree)");
    cmd->add_option("--edit", o->edit,
                    "per-frame edit: carve (erase the tool: a tunnel), grow (insert it: a trail), move (erase at the "
                    "previous position, insert at the new), none (default carve)");
    cmd->add_option("--tool", o->tool, "the edit's shape as a --shape spec (default 'sphere:radius=0.25')");
    cmd->add_option("--from", o->from, "tool offset x,y,z at the first frame (default -1,0,0)");
    cmd->add_option("--to", o->to, "tool offset x,y,z at the last frame (default 1,0,0)");
    cmd->add_option("--turn", o->turn, "turn the camera this many degrees over the animation (default 0)");
    cmd->add_option("--prefix", o->prefix, "frame file prefix: PREFIX_0000.png ..., PREFIX.gif, PREFIX-stats.json");
    cmd->add_option("--format", o->format, "frame image format extension (default png)");
    cmd->add_option("--fps", o->fps, "GIF frame rate (default 12)");
    cmd->add_flag("--no-gif", o->noGif, "write the frames only");
    cmd->add_flag("--allow-empty", o->allowEmpty,
                  "write the frames even when the first shows only the background (by default that fails: the "
                  "camera misses the scene)");
    o->view.size = "640x360";
    addViewOptions(*cmd, o->view);
    addInputOptions(*cmd, o->openOptions);
    addMemoryOption(*cmd, o->maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag : {"--output-dir", "--backend", "--edit", "--tool", "--from", "--to", "--turn", "--prefix",
                             "--format", "--no-gif", "--allow-empty"})
        rules.always(flag);
    rules.always("--frames").range(1, kMaxFrames);
    rules.when("--res", kProcedural | kMeshInput, "procedural scenes and mesh input").range(1, 4096);
    rules.when("--fps", kGif, "the GIF (not with --no-gif)").range(1, 100);
    cmd->callback([cmd, o] { runAnimate(*cmd, *o); });
}

} // namespace vdbvox::cli
