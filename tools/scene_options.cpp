// scene_options.cpp — the scene flags shared by generate, animate and Python, and the generation (host).
#include "scene_options.h"
#include "flag_rules.h"
#include "cli_util.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/volume/dense_volume.h"

namespace vdbvox::cli {

namespace {

constexpr int kMaxSceneResolution = 1 << 16;

std::string shapeHelp()
{
    std::string s =
        "shape to generate (or use --shape / --scene); the res^3 grid spans world [-1,1]^3. Shapes and parameters:";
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

Colouring defaultColouring(const SceneOptions& o)
{
    Colouring c;
    c.colour = parseColour8(o.colour, "--color");
    if (!o.palette.empty()) {
        c.palette = Palette::named(o.palette);
        c.by = o.paletteBy.empty() ? ColourBy::Y : Colouring::parseBy(o.paletteBy);
    } else if (!o.paletteBy.empty()) {
        c.palette = Palette::named("heat");
        c.by = Colouring::parseBy(o.paletteBy);
    }
    Colouring::defaultRange(c.by, c.lo, c.hi);
    return c;
}

} // namespace

std::string SceneOptions::label() const
{
    return !shape.empty() ? shape : !sceneFile.empty() ? sceneFile : "scene";
}

void addSceneOptions(CLI::App& cmd, SceneOptions& o, bool positional)
{
    if (positional) cmd.add_option("shape", o.shape, shapeHelp());
    cmd.add_option(
        "--param", o.params,
        "parameters of the positional shape, e.g. 'radius=0.5,center=0;0.2;0' (quote it: a shell ends a command at ;)");
    cmd.add_option("--shape", o.shapeSpecs,
                   "a layer 'name:key=value,...' (repeatable, folded in order); besides the shape's parameters: "
                   "op=union|intersection|difference, color=r;g;b[;a], palette=NAME, by=x|y|z|height|radius|density, "
                   "range=lo;hi. Later union layers paint over earlier ones.")
        ->allow_extra_args(false);
    cmd.add_option("--scene", o.sceneFile, "JSON scene file (docs/FORMATS.md, 'Scene files')");
    cmd.add_option("--color", o.colour, "default voxel colour r,g,b[,a] in 0..255 (default 230,140,60)");
    cmd.add_option("--palette", o.palette,
                   "default palette: grey, heat, terrain, rainbow, ocean (indexed by --by, default height)");
    cmd.add_option("--by", o.paletteBy, "what the palette is indexed by: x, y, z, height, radius, density");
    FlagRules& rules = flagRules(cmd);
    if (positional) rules.always("shape");
    rules.when("--param", kNamedShape, "a shape named on the command line (--shape specs carry their own)");
    for (const char* flag : {"--shape", "--scene", "--color", "--palette", "--by"})
        rules.when(flag, kProcedural, "procedural scenes");
}

Scene buildScene(const SceneOptions& o)
{
    const int sources =
        int(!o.shape.empty()) + int(!o.shapeSpecs.empty()) + int(!o.sceneFile.empty()) + int(!o.sceneText.empty());
    if (sources != 1)
        throw UsageError("give the scene one way: a shape name (with --param), --shape specs, or --scene FILE");
    if (!o.params.empty() && o.shape.empty())
        throw UsageError("--param goes with a positional shape name; --shape specs carry their own parameters");
    const Colouring colouring = defaultColouring(o);
    if (!o.sceneFile.empty()) return loadSceneFile(o.sceneFile, colouring);
    if (!o.sceneText.empty()) return parseSceneText(o.sceneText, "scene", colouring);
    Scene scene;
    if (!o.shapeSpecs.empty()) scene.root = parseShapeSpecs(o.shapeSpecs, colouring);
    else scene.root = makeLeaf(makeShape(o.shape, parseShapeParams(o.params)), colouring);
    return scene;
}

int sceneResolution(const Scene& scene, int res, const std::string& label)
{
    const int chosen = res >= 1 ? res : scene.resolution > 0 ? scene.resolution : 256;
    if (res == 0 || res < -1 || chosen > kMaxSceneResolution)
        throw Error(detail::concat(label, ": the resolution must be 1..", kMaxSceneResolution, ", got ",
                                   res == 0 || res < -1 ? res : chosen));
    return chosen;
}

std::unique_ptr<Volume> generateScene(const Scene& scene, const std::string& sceneLabel, int res,
                                      const BackendEntry& backend, int threads, const MemoryBudget& budget,
                                      const std::string& label, Statistics& stages)
{
    const Transform xform(2.0 / res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(res, res, res);
    // A dense grid is allocated whole, up front; what a sparse one will hold
    // is known only as it fills, so generation checks it after every chunk
    // of slabs (the staging of one chunk is known now).
    const bool dense = storageBackend(backend).name == DenseVolume::kName;
    const uint64_t staging = generateStagingBytes(*scene.root, xform, extent, threads);
    budget.require(staging + (dense ? backend.estimateBytes(extent, 0) : 0),
                   detail::concat(label, ": a ", res, "^3 ", backend.name, " volume"));
    MemoryBudget forVolume;
    forVolume.limitBytes = budget.limitBytes > staging ? budget.limitBytes - staging : 1;
    if (budget.limitBytes == 0) forVolume.limitBytes = 0;

    Stopwatch sw;
    auto volume = storageBackend(backend).create(extent, xform);
    GenerateStats gen;
    try {
        gen = generateInto(*volume, *scene.root, threads, false, &forVolume);
    } catch (const Interrupted&) {
        throw;
    } catch (const MemoryLimitError& e) {
        throw MemoryLimitError(label + ": " + e.what() + "; nothing was written");
    } catch (const Error& e) {
        throw Error(label + ": " + e.what() + "; nothing was written");
    }
    if (volume->activeVoxelCount() == 0)
        throw Error(label + ": " + sceneLabel + detail::concat(" covers no voxel centre of the ", res, "^3 grid") +
                    " (is it smaller than a voxel, or outside [-1,1]^3?); nothing was written");
    stages.add("generate_ms", sw.milliseconds());
    stages.add("voxels_evaluated", gen.voxelsEvaluated);
    return volume;
}

} // namespace vdbvox::cli
