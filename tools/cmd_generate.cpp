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

constexpr int kMaxResolution = 1 << 16;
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
};

void runGenerate(const CLI::App& cmd, const GenerateOptions& o)
{
    checkFlags(cmd, kProcedural | (o.scene.shape.empty() ? 0u : kNamedShape), "generating " + o.scene.label());
    const ThreadLimit threadLimit(o.threads);
    Stopwatch total;
    const Scene scene = buildScene(o.scene);
    const int res = o.res != kResFromScene ? o.res : scene.resolution > 0 ? scene.resolution : 256;
    if (res < 1 || res > kMaxResolution)
        throw Error(detail::concat(o.scene.sceneFile, ": the resolution must be 1..", kMaxResolution, ", got ", res));
    const BackendEntry& backend = chooseBackend(o.backend, o.output);
    requireOutputFile(o.output);
    refuseToClobber(o.noClobber, o.output);
    refuseToClobber(o.noClobber, o.statsJson);

    const Transform xform(2.0 / res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(res, res, res);
    // A dense grid is allocated whole, up front; what a sparse one will hold
    // is known only as it fills, so generation checks it after every chunk
    // of slabs (the staging of one chunk is known now).
    const MemoryBudget budget = memoryBudget(o.maxMemory);
    const bool dense = storageBackend(backend).name == DenseVolume::kName;
    const uint64_t staging = generateStagingBytes(*scene.root, xform, extent, o.threads);
    budget.require(staging + (dense ? backend.estimateBytes(extent, 0) : 0),
                   detail::concat(o.output, ": a ", res, "^3 ", backend.name, " volume"));
    MemoryBudget forVolume;
    forVolume.limitBytes = budget.limitBytes > staging ? budget.limitBytes - staging : 1;
    if (budget.limitBytes == 0) forVolume.limitBytes = 0;

    Stopwatch sw;
    auto volume = storageBackend(backend).create(extent, xform);
    GenerateStats gen;
    try {
        gen = generateInto(*volume, *scene.root, o.threads, false, &forVolume);
    } catch (const Interrupted&) {
        throw;
    } catch (const Error& e) {
        throw Error(o.output + ": " + e.what() + "; nothing was written");
    }
    if (volume->activeVoxelCount() == 0)
        throw Error(o.output + ": " + o.scene.label() +
                    detail::concat(" covers no voxel centre of the ", res, "^3 grid") +
                    " (is it smaller than a voxel, or outside [-1,1]^3?); nothing was written");
    const double generateMs = sw.milliseconds();
    sw.restart();
    saveAs(backend, *volume, o.output);
    const double saveMs = sw.milliseconds();

    Statistics stages;
    stages.add("generate_ms", generateMs);
    stages.add("save_ms", saveMs);
    stages.add("total_ms", total.milliseconds());
    stages.add("voxels_evaluated", gen.voxelsEvaluated);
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
                    "output file; its extension picks the backend or format (.vxd .mxo .vdb .nvdb .binvox .vox)")
        ->required();
    cmd->add_option("--res", o->res, "grid resolution per axis (default: the scene file's, else 256)");
    cmd->add_option("--backend", o->backend, "storage backend (default: from the output extension)");
    cmd->add_option("--threads", o->threads, "worker threads (default: all)");
    cmd->add_option("--stats-json", o->statsJson, "write timings and volume statistics as JSON");
    addMemoryOption(*cmd, o->maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag : {"--output", "--backend", "--stats-json"}) rules.always(flag);
    rules.always("--res").range(1, kMaxResolution);
    rules.always("--threads").atLeast(0).meaning("0 = every core");
    cmd->callback([cmd, o] { runGenerate(*cmd, *o); });
}

} // namespace vdbvox::cli
