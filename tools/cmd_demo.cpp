// cmd_demo.cpp — `vdbvox demo`: the main job on an embedded default scene, with
// no input file: generate a procedural scene into a backend, save it, render
// it with shadows and print the statistics.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "render_options.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>

namespace vdbvox::cli {

namespace {

struct DemoOptions {
    std::string outDir = "out";
    std::string backend = "dense";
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

void runDemo(const CLI::App& cmd, DemoOptions o)
{
    checkFlags(cmd, kProcedural | kVoxelRender | renderFacets(o.view.mode, o.view.shadows, !o.view.rotation.empty()),
               "the demo");
    Stopwatch total;
    const BackendEntry& backend = BackendRegistry::global().require(o.backend);
    std::error_code ec;
    std::filesystem::create_directories(o.outDir, ec);
    if (ec) throw Error(o.outDir + ": cannot create the output folder (" + ec.message() + ")");
    std::string ext = backend.extensions.empty() ? ".vox" : backend.extensions.front();
    const std::string volumePath = (std::filesystem::path(o.outDir) / ("demo" + ext)).string();
    const std::string imagePath = (std::filesystem::path(o.outDir) / "demo.png").string();
    const std::string statsPath = (std::filesystem::path(o.outDir) / "demo-stats.json").string();

    const Transform xform(2.0 / o.res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(o.res, o.res, o.res);
    memoryBudget(o.maxMemory)
        .require(backend.estimateBytes(extent, uint64_t(extent.volume()) / 4),
                 detail::concat("the ", o.res, "^3 demo scene"));

    Stopwatch sw;
    auto volume = backend.create(extent, xform);
    for (const auto& s : kScene) generateInto(*volume, *makeShape(s.name, parseShapeParams(s.params)), s.colour);
    Statistics stages;
    stages.add("generate_ms", sw.milliseconds());
    sw.restart();
    volume->save(volumePath);
    stages.add("save_ms", sw.milliseconds());

    Statistics notes;
    if (o.view.lights.empty()) o.view.lights.push_back("1.6,2.4,1.2,1,0.96,0.9,1.0");
    if (o.view.camera.empty() && o.view.rotation.empty()) o.view.camera = "1.9,1.25,2.6";
    if (o.view.lookAt.empty() && o.view.rotation.empty()) o.view.lookAt = "0,-0.25,0";
    const RenderSettings settings = makeRenderSettings(o.view, *volume, notes);
    const RenderResult result = CpuRenderer().render(volume->view(), volume->transform(), settings);
    stages.add("render_ms", result.renderMilliseconds);
    sw.restart();
    result.image.write(imagePath);
    stages.add("write_ms", sw.milliseconds());
    stages.add("total_ms", total.milliseconds());

    Statistics renderStats = result.statistics();
    renderStats.add("mode", renderModeName(settings.mode));
    renderStats.add("shadows", settings.shadows ? "on" : "off");
    printStatistics("demo scene (" + std::string(backend.name) + ") -> " + volumePath, volume->statistics());
    printStatistics("render -> " + imagePath, renderStats);
    printStatistics("timing", stages);
    nlohmann::json j{{"command", "demo"},
                     {"volume_file", volumePath},
                     {"image", imagePath},
                     {"volume", toJson(volume->statistics())},
                     {"render", toJson(renderStats)},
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
        "demo", "the main job on a built-in scene: generate, save, render with shadows, print statistics");
    cmd->add_option("--out-dir", o->outDir, "folder for demo.<ext>, demo.png and demo-stats.json (default out)");
    cmd->add_option("--backend", o->backend, "storage backend (default dense)");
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
