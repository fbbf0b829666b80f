// bench_edits.cpp — the cost of dynamic voxels per backend (SPEC use case 12;
// the thesis found edits the weak spot of sparse structures).  Each backend
// holds the same solid ball; an animation carves a travelling sphere out of
// it frame by frame through the backend's own edit operation.  Per frame:
// the edit (including the backend's own completion, e.g. the octree merge),
// rebuilding the renderable view (the NanoVDB copy for vdb), and a render.
// A single-voxel edit measures the fixed cost per change.  Every backend must
// end with the same voxels (checked before any figure is printed).
//
// Usage: bench_edits [--quick] [--threads N]          Runs on: host.
#include "bench_results.h"

#include "backends.h"

#include "vdbvox/procedural/animation.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/procedural/generate.h"

#include <cstdio>
#include <memory>

using namespace vdbvox;

int main(int argc, char** argv)
{
    registerAllBackends();
    bench::Results results("bench_edits", argc, argv);
    const bool quick = results.quick();
    const int threads = bench::threadsArgument(argc, argv);
    const int res = quick ? 64 : 256;
    const int frames = quick ? 4 : 16;
    std::printf("scene: solid ball r=0.8 at %d^3; edit: carve a sphere r=0.15 moving across it, %d frames; render "
                "640x360 first hit, %d threads\n",
                res, frames, threads);
    results.setting("scene", "solid ball r=0.8; a sphere r=0.15 carved along a line through it");
    results.setting("resolution", (long long)res);
    results.setting("frames", (long long)frames);
    results.setting("image", "640x360");
    results.setting("threads", (long long)threads);
    bench::Table& table = results.table(
        "edits", "per backend: base build, then medians over the frames of edit, view rebuild and render",
        {"backend", "base_build_ms", "edit_ms", "view_ms", "render_ms", "single_voxel_edit_ms", "memory_after_bytes"});

    Colouring ballColour;
    ballColour.colour = Rgba8(220, 120, 60, 255);
    const auto ball = parseShapeSpecs({"sphere:radius=0.8"}, ballColour);
    AnimationEdit edit;
    edit.kind = EditKind::Carve;
    edit.tool = parseShapeSpecs({"sphere:radius=0.15"}, Colouring());
    edit.from = DVec3(-0.9, 0.3, 0.4);
    edit.to = DVec3(0.9, 0.3, 0.4);

    uint64_t referenceCount = 0;
    for (const std::string& name :
         {std::string("dense"), std::string("vdb"), std::string("octree"), std::string("dag")}) {
        const BackendEntry& backend = BackendRegistry::global().require(name);
        const Transform xform(2.0 / res, DVec3(-1.0));
        auto volume = backend.create(CoordBBox::fromDim(res, res, res), xform);
        Stopwatch sw;
        generateInto(*volume, *ball, threads);
        volume->activeVoxelCount();
        volume->view();
        const double buildMs = sw.milliseconds();

        RenderSettings settings;
        settings.camera = autoFrameCamera({DVec3(-1.0), DVec3(1.0)}, 640, 360, 45.0);
        settings.lights = {autoLight({DVec3(-1.0), DVec3(1.0)}, settings.camera)};
        settings.threads = threads;
        std::vector<double> editMs, viewMs, renderMs;
        for (int f = 0; f < frames; ++f) {
            editMs.push_back(applyAnimationEdit(*volume, edit, f, frames, threads).milliseconds);
            sw.restart();
            const VolumeView v = volume->view();
            viewMs.push_back(sw.milliseconds());
            renderMs.push_back(CpuRenderer().render(v, xform, settings).renderMilliseconds);
        }
        // One voxel toggled on and off, each time made renderable again.
        const bench::Timing single = bench::measure(
            [&] {
                const Coord c(res / 2, res / 2, res / 2);
                volume->setVoxel(c, volume->getVoxel(c).isEmpty() ? Rgba8(1, 2, 3, 255) : Rgba8());
                volume->activeVoxelCount();
                volume->view();
            },
            2, quick ? 5 : 21);
        const uint64_t count = volume->activeVoxelCount();
        if (referenceCount == 0) referenceCount = count;
        bench::require(count == referenceCount, name + ": the carved ball differs from the dense backend's");
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        table.row({name, buildMs, median(editMs), median(viewMs), median(renderMs), single.medianMs,
                   (long long)volume->memoryBytes()});
    }
    std::printf("\n(edit, view and render: medians over the frames; 1-voxel edit: set or clear one voxel, then "
                "activeVoxelCount + view, median)\n");
    return results.finish();
}
