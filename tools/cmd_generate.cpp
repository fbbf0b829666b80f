// cmd_generate.cpp — `vdbvox generate`: a procedural shape, a CSG union of
// --shape specs or a JSON scene file, voxelized into a backend and saved.
// Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "scene_options.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/volume/dense_volume.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <limits>
#include <memory>

namespace vdbvox::cli {

namespace {

constexpr int kMaxResolution = 1 << 16; // the range --res is checked against (as generateScene does)
constexpr int kResFromScene = std::numeric_limits<int>::min(); // --res not given

struct GenerateOptions {
    SceneOptions scene;
    std::string output;
    std::string backend;
    std::string maxMemory;
    std::string statsJson;
    int res = kResFromScene;
    int threads = 0;
    bool noClobber = false;
    bool storeNormals = false;
};

void runGenerate(const CLI::App& cmd, const GenerateOptions& o)
{
    checkFlags(cmd, kProcedural | (o.scene.shape.empty() ? 0u : kNamedShape), "generating " + o.scene.label());
    const ThreadLimit threadLimit(o.threads);
    Stopwatch total;
    const Scene scene = buildScene(o.scene);
    const int res = sceneResolution(scene, o.res == kResFromScene ? -1 : o.res,
                                    o.scene.sceneFile.empty() ? o.output : o.scene.sceneFile);
    const BackendEntry& backend = chooseBackend(o.backend, o.output);
    requireOutputFile(o.output);
    refuseToClobber(o.noClobber, o.output);
    refuseToClobber(o.noClobber, o.statsJson);

    Statistics stages;
    auto volume =
        generateScene(scene, o.scene.label(), res, backend, o.threads, memoryBudget(o.maxMemory), o.output, stages);
    if (o.storeNormals) {
        Stopwatch normalsTime;
        stages.add("stored_normals", storeSceneNormals(*volume, *scene.root, o.threads));
        stages.add("normals_ms", normalsTime.milliseconds());
    }
    Stopwatch sw;
    saveAs(backend, *volume, o.output);
    stages.add("save_ms", sw.milliseconds());
    stages.add("total_ms", total.milliseconds());
    const std::string what = o.scene.label();
    printStatistics("generated " + what + " -> " + o.output, volume->statistics());
    printStatistics("timing", stages);
    if (!o.statsJson.empty()) {
        nlohmann::json j{{"command", "generate"},
                         {"shape", what},
                         {"resolution", res},
                         {"output", o.output},
                         {"volume", toJson(volume->statistics())},
                         {"stages", toJson(stages)},
                         {"machine", machineJson()}};
        writeJsonFile(o.statsJson, j);
    }
}

} // namespace

void addGenerateCommand(CLI::App& app)
{
    auto o = std::make_shared<GenerateOptions>();
    CLI::App* cmd = app.add_subcommand(
        "generate",
        "voxelize a procedural shape or a CSG scene (--shape layers, --scene FILE) into a backend and save it");
    addSceneOptions(*cmd, o->scene, true);
    cmd->add_option("-o,--output", o->output,
                    "output file; its extension picks the backend or format (.vxd .mxo .svdag .vdb .nvdb .binvox .vox)")
        ->required();
    cmd->add_option("--res", o->res, "grid resolution per axis (default: the scene file's, else 256)");
    cmd->add_option("--backend", o->backend, "storage backend (default: from the output extension)");
    cmd->add_option("--threads", o->threads, "worker threads (default: all)");
    cmd->add_option("--stats-json", o->statsJson, "write timings and volume statistics as JSON");
    cmd->add_flag("--store-normals", o->storeNormals,
                  "keep each surface voxel's normal (the implicit function's gradient, 16-bit octahedral) for "
                  "--normals stored");
    addMemoryOption(*cmd, o->maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag : {"--output", "--backend", "--stats-json", "--store-normals"}) rules.always(flag);
    rules.always("--res").range(1, kMaxResolution);
    rules.always("--threads").atLeast(0).meaning("0 = every core");
    cmd->callback([cmd, o] { runGenerate(*cmd, *o); });
}

} // namespace vdbvox::cli
