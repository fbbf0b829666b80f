// cmd_compare.cpp — `vdbvox compare A B`: renders two sources (voxel files in
// their own or a chosen backend, or a mesh through the Embree baseline) with
// one camera and one set of lights, writes them side by side, and reports
// PSNR, the fraction of differing pixels and both timings.  Sources whose
// world bounds differ (a .vox has no voxel size) are warned about, or with
// --align each is framed in its own bounds.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "render_options.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/image/compare.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/volume/volume.h"
#include "vdbvox/mesh/mesh_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

namespace vdbvox::cli {

namespace {

struct CompareOptions {
    std::string inputA, inputB;
    std::string backendA, backendB;
    std::string output;
    std::string statsJson;
    std::string maxMemory;
    bool noClobber = false;
    bool align = false;
    bool allowEmpty = false; ///< compare even when neither render shows anything
    OpenOptions openOptions;
    ViewOptions view;
};

/// One side: a voxel volume (maybe converted) or a mesh with its Embree scene.
struct Source {
    std::string label;
    std::unique_ptr<Volume> volume;
    std::unique_ptr<Mesh> mesh;
    std::unique_ptr<EmbreeRenderer> embree;
    DVec3 lo, hi;
};

Source load(const std::string& path, const std::string& backend, const CompareOptions& o)
{
    Source s;
    if (isMeshFile(path)) {
        if (!backend.empty() && backend != "mesh")
            throw UsageError(path + " is a mesh: it is compared through the Embree baseline (backend 'mesh'), not '" +
                             backend + "'; voxelize it first with vdbvox convert");
        s.mesh = std::make_unique<Mesh>(loadMesh(path));
        if ((*s.mesh).isPointCloud())
            throw Error(path + ": a point cloud (vertices, no faces): the Embree baseline ray-traces triangles; "
                               "voxelize it with vdbvox convert and render the voxels");
        s.mesh->bounds(s.lo, s.hi);
        if (o.align) {
            // The cube around the mesh onto [-1,1]^3, as for volumes below.
            const Transform unit = unitCubeTransform(Transform(1.0, DVec3(0.0)), {s.lo, s.hi});
            for (DVec3& p : s.mesh->positions) p = unit.indexToWorld(p);
            s.mesh->bounds(s.lo, s.hi);
        }
        s.embree = std::make_unique<EmbreeRenderer>(*s.mesh);
        s.label = path + " (mesh, Embree)";
        return s;
    }
    if (backend == "mesh") throw UsageError("backend 'mesh' renders a polygon mesh; " + path + " is a voxel file");
    s.volume = BackendRegistry::global().open(path, o.openOptions);
    if (!backend.empty() && backend != s.volume->backendName()) {
        const BackendEntry& target = BackendRegistry::global().require(backend);
        memoryBudget(o.maxMemory)
            .require(target.estimateBytes(s.volume->extent(), s.volume->activeVoxelCount()),
                     "converting " + path + " to the " + target.name + " backend");
        s.volume = convertVolume(*s.volume, target);
    }
    if (o.align) s.volume->setTransform(unitCubeTransform(s.volume->transform(), s.volume->worldBounds()));
    const WorldBox box = s.volume->worldBounds();
    s.lo = box.lo;
    s.hi = box.hi;
    s.label = path + " (" + s.volume->backendName() + ")";
    return s;
}

/// Whether two sources sit in different places or at different scales: a
/// corner of their boxes further apart than 1% of the larger diagonal.
bool boundsDiffer(const Source& a, const Source& b)
{
    const double scale = std::max(glm::length(a.hi - a.lo), glm::length(b.hi - b.lo));
    const double apart = std::max(glm::length(a.lo - b.lo), glm::length(a.hi - b.hi));
    return apart > 0.01 * scale;
}

std::string boxText(const Source& s)
{
    return detail::concat("[", s.lo.x, ",", s.lo.y, ",", s.lo.z, "]..[", s.hi.x, ",", s.hi.y, ",", s.hi.z, "]");
}

RenderResult renderSource(const Source& s, const char* side, const ViewOptions& view, RenderSettings settings,
                          Statistics& notes)
{
    if (s.embree) {
        if (settings.mode != RenderMode::First) throw UsageError("the mesh baseline renders --mode first only");
        return s.embree->render(settings);
    }
    applyStoredNormals(settings, view, *s.volume, notes, std::string(side) + "_normals");
    return CpuRenderer().render(s.volume->view(), s.volume->transform(), settings);
}

void runCompare(const CLI::App& cmd, const CompareOptions& o)
{
    const uint32_t inputs = inputFacets(o.inputA) | inputFacets(o.inputB);
    checkFlags(cmd,
               (inputs & ~kMeshInput) | ((inputs & kVoxelInput) ? kVoxelRender : 0u) |
                   renderFacets(o.view.mode, o.view.shadows, !o.view.rotation.empty()),
               "comparing " + describeInput(o.inputA) + " with " + describeInput(o.inputB));
    Image::checkWritablePath(o.output);
    refuseToClobber(o.noClobber, o.output);
    refuseToClobber(o.noClobber, o.statsJson);
    if (!o.statsJson.empty()) checkWritable(o.statsJson);
    int width = 0, height = 0;
    parseImageSize(o.view.size, width, height);
    memoryBudget(o.maxMemory)
        .require(uint64_t(width) * uint64_t(height) * sizeof(Vec4) * (4 + uint64_t(o.view.spp > 1 ? o.view.spp : 0)),
                 "two images, their composite and a supersampled frame");

    requireInputFile(o.inputA);
    requireInputFile(o.inputB);
    const Source a = load(o.inputA, o.backendA, o), b = load(o.inputB, o.backendB, o);
    // One camera for both: framed on the union of their bounds.
    const DVec3 lo = glm::min(a.lo, b.lo), hi = glm::max(a.hi, b.hi);
    Statistics notes;
    if (!o.align && boundsDiffer(a, b)) {
        const std::string warning =
            "the sources' world bounds differ (" + boxText(a) + " and " + boxText(b) +
            "), so the images compare placement as well as voxels; --align frames each in its own bounds";
        std::fprintf(stderr, "vdbvox: warning: %s\n", warning.c_str());
        notes.add("warning", warning);
    }
    if (o.align) notes.add("aligned", "each source's bounds framed as world [-1,1]^3");
    const RenderSettings settings = makeRenderSettings(o.view, lo, hi, notes);
    const RenderResult ra = renderSource(a, "a", o.view, settings, notes),
                       rb = renderSource(b, "b", o.view, settings, notes);
    // Two background images are identical and say nothing: the camera
    // misses both sources.  (One empty side is a difference, and reported.)
    if (!o.allowEmpty && showsOnlyBackground(ra.image, o.view))
        requireSomethingShown(rb.image, o.view, notes, o.output, " or pass --allow-empty to compare them anyway",
                              "both");
    const ImageDifference diff = compareImages(ra.image, rb.image);

    Image side(width * 2, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            side.at(x, y) = ra.image.at(x, y);
            side.at(width + x, y) = rb.image.at(x, y);
        }
    // A mapped .mxo shrunk by another program while rendering read zeros.
    for (const Source* s : {&a, &b})
        if (s->volume) s->volume->requireSourceIntact();
    side.write(o.output);

    Statistics s;
    s.add("a", a.label);
    s.add("b", b.label);
    s.add("a_render_ms", ra.renderMilliseconds);
    s.add("b_render_ms", rb.renderMilliseconds);
    s.add("b_over_a_time", ra.renderMilliseconds > 0 ? rb.renderMilliseconds / ra.renderMilliseconds : 0.0);
    s.add("a_device", ra.device);
    s.add("b_device", rb.device);
    auto db = [](double v) { return std::isinf(v) ? std::string("inf (identical)") : detail::concat(v); };
    s.add("psnr_db", db(diff.psnr));
    s.add("shading_psnr_db",
          diff.bothCoveredFraction > 0.0 ? db(diff.shadingPsnr) : std::string("none (no pixel both cover)"));
    s.add("silhouette_pixels", diff.silhouetteFraction);
    s.add("both_covered_pixels", diff.bothCoveredFraction);
    s.add("differing_pixels", diff.differingFraction);
    s.add("image", detail::concat(width, "x", height, " each, side by side -> ", o.output));
    s.append(notes);
    printStatistics("compare", s);
    if (!o.statsJson.empty())
        writeJsonFile(
            o.statsJson,
            nlohmann::json{{"command", "compare"},
                           {"a", toJson(ra.statistics())},
                           {"b", toJson(rb.statistics())},
                           {"psnr_db", std::isinf(diff.psnr) ? nlohmann::json("inf") : nlohmann::json(diff.psnr)},
                           {"shading_psnr_db",
                            std::isinf(diff.shadingPsnr) ? nlohmann::json("inf") : nlohmann::json(diff.shadingPsnr)},
                           {"silhouette_pixels", diff.silhouetteFraction},
                           {"both_covered_pixels", diff.bothCoveredFraction},
                           {"differing_pixels", diff.differingFraction},
                           {"summary", toJson(s)},
                           {"machine", machineJson()}});
}

} // namespace

void addCompareCommand(CLI::App& app)
{
    auto o = std::make_shared<CompareOptions>();
    CLI::App* cmd = app.add_subcommand(
        "compare", "render two sources with one camera: a side-by-side image, PSNR, differing pixels, both timings");
    cmd->add_option("a", o->inputA, "first voxel file or mesh")->required();
    cmd->add_option("b", o->inputB, "second voxel file or mesh (may be the same file with another --backend-b)")
        ->required();
    cmd->add_option("-o,--output", o->output, "side-by-side image (A left, B right)")->required();
    cmd->add_option("--backend-a", o->backendA, "backend to render A in (default: its file's; 'mesh' for meshes)");
    cmd->add_option("--backend-b", o->backendB, "backend to render B in");
    cmd->add_option("--stats-json", o->statsJson, "write both renders' statistics and the comparison as JSON");
    addViewOptions(*cmd, o->view);
    addInputOptions(*cmd, o->openOptions);
    addMemoryOption(*cmd, o->maxMemory);
    addNoClobberOption(*cmd, o->noClobber);
    cmd->add_flag("--align", o->align,
                  "frame each source in its own bounds (the cube around each mapped onto world [-1,1]^3, where "
                  "--camera and --look-at then are), for sources placed or scaled differently");
    cmd->add_flag("--allow-empty", o->allowEmpty,
                  "compare even when both renders show only the background (by default that fails: the camera "
                  "misses both sources)");
    for (const char* flag :
         {"a", "b", "--output", "--backend-a", "--backend-b", "--stats-json", "--align", "--allow-empty"})
        flagRules(*cmd).always(flag);
    cmd->callback([cmd, o] { runCompare(*cmd, *o); });
}

} // namespace vdbvox::cli
