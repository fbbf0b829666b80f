// cmd_animate.cpp — `vdbvox animate` (SPEC use case 12): a procedural scene
// built into a backend, then N frames, each preceded by a voxel edit through
// the backend's own edit operations and optionally a camera turn; numbered
// frames, an animated GIF and per-frame statistics (edit, view, render time,
// memory).  The per-backend edit cost is the measurement.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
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

#include <nlohmann/json.hpp>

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
};

constexpr int kMaxFrames = 100000;

std::string framePath(const AnimateOptions& o, int frame)
{
    char name[64];
    std::snprintf(name, sizeof name, "_%04d.", frame);
    return (std::filesystem::path(o.outputDir) / (o.prefix + name + o.format)).string();
}

void runAnimate(const AnimateOptions& o)
{
    Stopwatch total;
    if (o.frames < 1 || o.frames > kMaxFrames) throw UsageError(detail::concat("--frames must be 1..", kMaxFrames));
    if (o.res < 1 || o.res > 4096) throw UsageError("--res must be 1..4096");
    if (o.fps < 1 || o.fps > 100) throw UsageError("--fps must be 1..100");
    if (o.prefix.empty() || o.prefix.find('/') != std::string::npos)
        throw UsageError("--prefix is a file name prefix without '/'");
    std::error_code ec;
    if (!std::filesystem::is_directory(o.outputDir, ec))
        throw Error(o.outputDir + ": the output folder does not exist (create it first)");
    const std::string gifPath = (std::filesystem::path(o.outputDir) / (o.prefix + ".gif")).string();
    const std::string statsPath = (std::filesystem::path(o.outputDir) / (o.prefix + "-stats.json")).string();
    Image::checkWritablePath(framePath(o, 0));
    for (int f = 0; f < o.frames; ++f) refuseToClobber(o.noClobber, framePath(o, f));
    if (!o.noGif) refuseToClobber(o.noClobber, gifPath);
    refuseToClobber(o.noClobber, statsPath);

    const Scene scene = buildScene(o.scene);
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
    auto volume = storageBackend(backend).create(extent, xform);
    generateInto(*volume, *scene.root, view.threads);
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
    writeJsonFile(statsPath, nlohmann::json{{"command", "animate"},
                                            {"scene", o.scene.label()},
                                            {"resolution", o.res},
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
        "animate", "render frames of a procedural scene while a tool shape carves, grows or moves through it "
                   "(numbered frames, an animated GIF, per-frame edit/render statistics)");
    addSceneOptions(*cmd, o->scene, true);
    cmd->add_option("-o,--output-dir", o->outputDir, "existing folder for the frames, the GIF and the statistics")
        ->required();
    cmd->add_option("--frames", o->frames, "number of frames (default 24)");
    cmd->add_option("--res", o->res, "grid resolution per axis over world [-1,1]^3 (default 128)");
    cmd->add_option("--backend", o->backend, "backend whose edits are measured: dense, octree, vdb (default octree)");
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
    o->view.size = "640x360";
    addViewOptions(*cmd, o->view);
    addMemoryOption(*cmd, o->maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    cmd->callback([o] { runAnimate(*o); });
}

} // namespace vdbvox::cli
