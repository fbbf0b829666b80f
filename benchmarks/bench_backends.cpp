// bench_backends.cpp — per-backend build time, memory and first-hit render
// time of the same procedural voxels (a torus shell around a ball), side by
// side.  The images of all backends must be identical (checked before any
// figure is printed).  Runs on: host (CPU renderer).
//
// Usage: bench_backends [--quick] [--threads N]
#include "bench_results.h"

#include "backends.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <cstdio>
#include <memory>

using namespace vdbvox;

int main(int argc, char** argv)
{
    registerAllBackends();
    bench::Results results("bench_backends", argc, argv);
    const bool quick = results.quick();
    const int threads = bench::threadsArgument(argc, argv);
    const std::vector<int> resolutions = quick ? std::vector<int>{64, 128} : std::vector<int>{128, 256, 512};
    const int width = quick ? 320 : 1920, height = quick ? 180 : 1080;
    const int reps = quick ? 3 : 5;
    std::printf("scene: torus (major 0.6, minor 0.25) with a 0.3 ball inside, hollow shells one voxel thick\n");
    std::printf("render: first hit + 1 point light, %dx%d, %d threads; median of %d after 1 warm-up\n", width, height,
                threads, reps);
    results.setting("scene", "torus shell (major 0.6, minor 0.25) around a ball shell (r 0.3)");
    results.setting("image", std::to_string(width) + "x" + std::to_string(height));
    results.setting("threads", (long long)threads);
    results.setting("repetitions", (long long)reps);
    bench::Table& table = results.table("backends", "per backend: build, memory, first-hit render",
                                        {"res", "backend", "voxels", "memory_bytes", "bytes_per_voxel", "build_ms",
                                         "render_ms", "render_spread_pct", "mrays_per_s"});

    for (int res : resolutions) {
        const Transform xform(2.0 / res, DVec3(-1.0));
        const CoordBBox extent = CoordBBox::fromDim(res, res, res);
        // A shell: the torus minus a slightly thinner torus, so the voxels form
        // surfaces like a voxelized mesh rather than solids.
        DenseVolume staging(extent, xform);
        generateInto(staging, *makeShape("torus", parseShapeParams("major=0.6,minor=0.25")), Rgba8(230, 140, 60, 255));
        const double inner = 0.25 - 1.5 * (2.0 / res);
        generateInto(staging, *makeShape("torus", parseShapeParams("major=0.6,minor=" + std::to_string(inner))),
                     Rgba8(0, 0, 0, 0));
        generateInto(staging, *makeShape("sphere", parseShapeParams("radius=0.3")), Rgba8(70, 130, 220, 255));
        std::vector<VoxelRecord> voxels;
        staging.forEachActive([&](const Coord& c, Rgba8 v) { voxels.push_back({c, v}); });

        RenderSettings settings;
        settings.camera = autoFrameCamera(staging.worldBounds(), width, height, 45.0);
        settings.lights = {autoLight(staging.worldBounds(), settings.camera)};
        settings.threads = threads;

        std::vector<Vec4> referenceImage;
        for (const std::string& name : BackendRegistry::global().names()) {
            const BackendEntry& backend = BackendRegistry::global().require(name);
            std::unique_ptr<Volume> volume;
            const bench::Timing build = bench::measure(
                [&] {
                    volume = backend.create(extent, xform);
                    volume->insertBatch(voxels.data(), voxels.size());
                    volume->activeVoxelCount(); // completes any deferred build
                },
                1, reps);
            bench::require(volume->activeVoxelCount() == voxels.size(), name + " lost voxels");
            RenderResult result;
            const bench::Timing render = bench::measure(
                [&] { result = CpuRenderer().render(volume->view(), volume->transform(), settings); }, 1, reps);
            if (referenceImage.empty()) referenceImage = result.image.pixels();
            bench::require(result.image.pixels() == referenceImage, name + " image differs from the first backend's");
            const double mrays = double(result.rays) / (render.medianMs * 1e-3) * 1e-6;
            table.row({(long long)res, name, (long long)voxels.size(), (long long)volume->memoryBytes(),
                       double(volume->memoryBytes()) / double(voxels.size()), build.medianMs, render.medianMs,
                       render.spreadPercent(), mrays});
        }
    }
    std::printf("\nchecks passed: every backend holds every voxel and renders the identical image\n");
    return results.finish();
}
