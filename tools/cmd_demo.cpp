// cmd_demo.cpp — `vdbvox demo`: the main job on an embedded default scene, with
// no input file: the procedural scene built in every storage backend (dense,
// the MX octree, OpenVDB), each rendered with shadows and its acceleration,
// the images required identical, and one table of what each costs: voxels,
// memory, bytes per voxel, build and render time, rays per second.  Saves
// the scene in one backend's format and the image.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "render_options.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/image/compare.h"
#include "vdbvox/image/image.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

namespace vdbvox::cli {

namespace {

struct DemoOptions {
    std::string outDir = "out";
    std::string backend = "octree"; ///< the backend whose file is saved
    std::string maxMemory;
    int res = 192;
    ViewOptions view;
};

struct SceneShape {
    const char* name;
    const char* params;
    Rgba8 colour;
};

// A torus around a ball, standing on a floor slab: curved and flat surfaces,
// a hole to see through, and shadows cast onto the floor.  Later shapes
// overwrite earlier ones where they overlap.
const SceneShape kScene[] = {
    {"box", "center=0;-0.62;0,half_size=0.95;0.05;0.95", Rgba8(200, 200, 205, 255)},
    {"torus", "center=0;-0.1;0,major=0.58,minor=0.2", Rgba8(235, 130, 45, 255)},
    {"sphere", "center=0;-0.1;0,radius=0.3", Rgba8(70, 130, 220, 255)},
};

/// One backend's share of the demo: the scene built in it and rendered.
struct BackendRun {
    std::string name;
    std::unique_ptr<Volume> volume;
    double buildMs = 0.0;
    RenderResult render;
};

/// The scene generated into `backend`, timed to the end of its build.
BackendRun buildScene(const BackendEntry& backend, const CoordBBox& extent, const Transform& xform)
{
    BackendRun run;
    run.name = backend.name;
    Stopwatch sw;
    run.volume = backend.create(extent, xform);
    for (const auto& s : kScene) generateInto(*run.volume, *makeShape(s.name, parseShapeParams(s.params)), s.colour);
    run.volume->activeVoxelCount(); // completes deferred builds (the octree's) inside the timing
    run.buildMs = sw.milliseconds();
    return run;
}

void printTable(const std::vector<BackendRun>& runs)
{
    std::printf("\n%-8s %10s %12s %10s %10s %10s %9s\n", "backend", "voxels", "memory", "B/voxel", "build_ms",
                "render_ms", "Mrays/s");
    for (const BackendRun& r : runs) {
        const uint64_t voxels = r.volume->activeVoxelCount();
        const uint64_t bytes = r.volume->memoryBytes();
        std::printf("%-8s %10llu %12s %10.2f %10.1f %10.1f %9.2f\n", r.name.c_str(),
                    static_cast<unsigned long long>(voxels), formatBytes(bytes).c_str(),
                    voxels ? double(bytes) / double(voxels) : 0.0, r.buildMs, r.render.renderMilliseconds,
                    double(r.render.rays) / (r.render.renderMilliseconds * 1e3));
    }
    std::printf("\n");
}

void runDemo(const CLI::App& cmd, DemoOptions o)
{
    checkFlags(cmd, kProcedural | kVoxelRender | renderFacets(o.view.mode, o.view.shadows, !o.view.rotation.empty()),
               "the demo");
    Stopwatch total;
    const BackendEntry& saved = BackendRegistry::global().require(o.backend);
    std::error_code ec;
    std::filesystem::create_directories(o.outDir, ec);
    if (ec) throw Error(o.outDir + ": cannot create the output folder (" + ec.message() + ")");
    std::string ext = saved.extensions.empty() ? ".vox" : saved.extensions.front();
    const std::string volumePath = (std::filesystem::path(o.outDir) / ("demo" + ext)).string();
    const std::string imagePath = (std::filesystem::path(o.outDir) / "demo.png").string();
    const std::string statsPath = (std::filesystem::path(o.outDir) / "demo-stats.json").string();
    // Checked now, before any work: this also loads the image plugin while
    // the process has one thread (a library loaded beside busy worker
    // threads pays for every page it protects, over a second here).
    Image::checkWritablePath(imagePath);

    // Every storage backend holds the scene at once.
    const Transform xform(2.0 / o.res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(o.res, o.res, o.res);
    std::vector<const BackendEntry*> backends;
    for (const std::string& name : BackendRegistry::global().names()) {
        const BackendEntry& e = BackendRegistry::global().require(name);
        if (e.storage.empty() && e.create) backends.push_back(&e);
    }
    uint64_t estimate = 0;
    for (const BackendEntry* b : backends) estimate += b->estimateBytes(extent, uint64_t(extent.volume()) / 4);
    memoryBudget(o.maxMemory)
        .require(estimate, detail::concat("the ", o.res, "^3 demo scene in ", backends.size(), " backends"));

    if (o.view.lights.empty()) o.view.lights.push_back("1.6,2.4,1.2,1,0.96,0.9,1.0");
    if (o.view.camera.empty() && o.view.rotation.empty()) o.view.camera = "1.9,1.25,2.6";
    if (o.view.lookAt.empty() && o.view.rotation.empty()) o.view.lookAt = "0,-0.25,0";

    // Build and render in each; every backend must give the same picture.
    std::vector<BackendRun> runs;
    Statistics notes;
    RenderSettings settings;
    for (const BackendEntry* b : backends) {
        BackendRun run = buildScene(*b, extent, xform);
        if (runs.empty()) settings = makeRenderSettings(o.view, *run.volume, notes);
        run.render = CpuRenderer().render(run.volume->view(), run.volume->transform(), settings);
        if (!runs.empty()) {
            const ImageDifference d = compareImages(runs.front().render.image, run.render.image);
            if (d.differingFraction > 0.0)
                throw Error(detail::concat("the ", run.name, " backend's image differs from the ", runs.front().name,
                                           " backend's in ", d.differingFraction * 100.0,
                                           "% of the pixels: a backend stores or traverses the scene wrongly"));
        }
        runs.push_back(std::move(run));
    }
    const BackendRun* keep = &runs.front();
    for (const BackendRun& r : runs)
        if (r.name == storageBackend(saved).name) keep = &r;

    Stopwatch sw;
    saveAs(saved, *keep->volume, volumePath);
    const double saveMs = sw.milliseconds();
    sw.restart();
    keep->render.image.write(imagePath);
    const double writeMs = sw.milliseconds();

    Statistics renderStats = keep->render.statistics();
    renderStats.add("mode", renderModeName(settings.mode));
    renderStats.add("shadows", settings.shadows ? "on" : "off");
    renderStats.add("identical_across_backends", true);
    printStatistics("demo scene -> " + volumePath + " (" + keep->name + ")", keep->volume->statistics());
    printStatistics("render -> " + imagePath, renderStats);
    printTable(runs);
    Statistics stages;
    stages.add("save_ms", saveMs);
    stages.add("write_ms", writeMs);
    stages.add("total_ms", total.milliseconds());
    printStatistics("timing", stages);

    nlohmann::json perBackend = nlohmann::json::array();
    for (const BackendRun& r : runs) {
        const uint64_t voxels = r.volume->activeVoxelCount();
        perBackend.push_back({{"backend", r.name},
                              {"voxels", voxels},
                              {"memory_bytes", r.volume->memoryBytes()},
                              {"bytes_per_voxel", voxels ? double(r.volume->memoryBytes()) / double(voxels) : 0.0},
                              {"build_ms", r.buildMs},
                              {"render", toJson(r.render.statistics())}});
    }
    nlohmann::json j{{"command", "demo"},
                     {"volume_file", volumePath},
                     {"image", imagePath},
                     {"volume", toJson(keep->volume->statistics())},
                     {"render", toJson(renderStats)},
                     {"backends", perBackend},
                     {"stages", toJson(stages)},
                     {"machine", machineJson()}};
    writeJsonFile(statsPath, j);
    std::printf("statistics written to %s\n", statsPath.c_str());
}

} // namespace

void addDemoCommand(CLI::App& app)
{
    auto o = std::make_shared<DemoOptions>();
    o->view.shadows = true;
    o->view.size = "960x540";
    CLI::App* cmd = app.add_subcommand(
        "demo", "the main job on a built-in scene: build it in every backend, render each with shadows (the "
                "images must match), print what each costs, save the image, the scene and the statistics");
    cmd->add_option("--out-dir", o->outDir, "folder for demo.<ext>, demo.png and demo-stats.json (default out)");
    cmd->add_option("--backend", o->backend,
                    "the backend whose file is saved as demo.<ext> (default octree; every backend is built, "
                    "rendered and measured)");
    cmd->add_option("--res", o->res, "scene resolution per axis (default 192)");
    addMemoryOption(*cmd, o->maxMemory);
    addViewOptions(*cmd, o->view);
    FlagRules& rules = flagRules(*cmd);
    rules.always("--out-dir");
    rules.always("--backend");
    rules.always("--res").range(8, 4096);
    cmd->callback([cmd, o] { runDemo(*cmd, *o); });
}

} // namespace vdbvox::cli
