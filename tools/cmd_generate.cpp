// cmd_generate.cpp — `vdbvox generate`: a procedural shape voxelized into a
// backend and saved.  Runs on: host.
#include "cli_util.h"
#include "commands.h"

#include "vdbvox/binary_io.h"
#include "vdbvox/error.h"
#include "vdbvox/procedural.h"
#include "vdbvox/stopwatch.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

namespace vdbvox::cli {

namespace {

struct GenerateOptions {
    std::string shape;
    std::string params;
    std::string output;
    std::string backend;
    std::string colour = "230,140,60";
    std::string maxMemory;
    std::string statsJson;
    int res = 256;
    int threads = 0;
    bool noClobber = false;
};

constexpr int kMaxResolution = 1 << 16;

std::string shapeHelp()
{
    std::string s = "shape to generate; the res^3 grid spans world [-1,1]^3. Shapes and parameters:";
    for (const auto& info : shapeCatalogue()) {
        s += "\n    " + info.name + ": " + info.help;
        for (const auto& p : info.parameters) {
            s += "\n      " + p.name + "=";
            for (size_t i = 0; i < p.defaults.size(); ++i) s += (i ? ";" : "") + detail::concat(p.defaults[i]);
            s += "  " + p.help;
        }
    }
    return s;
}

void runGenerate(const GenerateOptions& o)
{
    Stopwatch total;
    if (o.res < 1 || o.res > kMaxResolution)
        throw UsageError(detail::concat("--res must be 1..", kMaxResolution, ", got ", o.res));
    if (o.threads < 0) throw UsageError("--threads must be >= 0");
    const BackendEntry& backend = chooseBackend(o.backend, o.output);
    checkWritable(o.output);
    refuseToClobber(o.noClobber, o.output);
    refuseToClobber(o.noClobber, o.statsJson);
    const auto shape = makeShape(o.shape, parseShapeParams(o.params));
    const Rgba8 colour = parseColour8(o.colour, "--color");

    const Transform xform(2.0 / o.res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(o.res, o.res, o.res);
    const uint64_t estimate = backend.estimateBytes(extent, estimateShapeVoxels(*shape, xform, o.res));
    memoryBudget(o.maxMemory).require(estimate, detail::concat("a ", o.res, "^3 ", backend.name, " volume"));

    Stopwatch sw;
    auto volume = storageBackend(backend).create(extent, xform);
    if (!(volume->extent() == extent)) {
        const CoordBBox e = volume->extent();
        std::printf("note: the %s backend holds %lldx%lldx%lld voxels; --res %d was rounded up to that cube\n",
                    backend.name.c_str(), static_cast<long long>(e.dim(0)), static_cast<long long>(e.dim(1)),
                    static_cast<long long>(e.dim(2)), o.res);
    }
    const GenerateStats gen = generateInto(*volume, *shape, colour, o.threads);
    const double generateMs = sw.milliseconds();
    sw.restart();
    saveAs(backend, *volume, o.output);
    const double saveMs = sw.milliseconds();

    Statistics stages;
    stages.add("generate_ms", generateMs);
    stages.add("save_ms", saveMs);
    stages.add("total_ms", total.milliseconds());
    stages.add("voxels_evaluated", gen.voxelsEvaluated);
    printStatistics("generated " + o.shape + " -> " + o.output, volume->statistics());
    printStatistics("timing", stages);
    if (!o.statsJson.empty()) {
        nlohmann::json j{{"command", "generate"}, {"shape", o.shape}, {"resolution", o.res},
                         {"output", o.output}, {"volume", toJson(volume->statistics())},
                         {"stages", toJson(stages)}, {"machine", machineJson()}};
        writeJsonFile(o.statsJson, j);
    }
}

} // namespace

void addGenerateCommand(CLI::App& app)
{
    auto o = std::make_shared<GenerateOptions>();
    CLI::App* cmd = app.add_subcommand("generate", "voxelize a procedural shape into a backend and save it");
    cmd->add_option("shape", o->shape, shapeHelp())->required();
    cmd->add_option("-o,--output", o->output, "output file; its extension picks the backend (.vxd dense, .mxo octree)")
        ->required();
    cmd->add_option("--res", o->res, "grid resolution per axis (default 256)");
    cmd->add_option("--param", o->params, "shape parameters, e.g. 'radius=0.5,center=0;0.2;0' (quote it: a shell ends a command at ;)");
    cmd->add_option("--backend", o->backend, "storage backend (default: from the output extension)");
    cmd->add_option("--color", o->colour, "voxel colour r,g,b[,a] in 0..255 (default 230,140,60)");
    cmd->add_option("--threads", o->threads, "worker threads (default: all)");
    cmd->add_option("--stats-json", o->statsJson, "write timings and volume statistics as JSON");
    addMemoryOption(*cmd, o->maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    cmd->callback([o] { runGenerate(*o); });
}

} // namespace vdbvox::cli
