// bench_gpu.cpp — CPU vs CUDA render time per view (dense, octree, NanoVDB)
// across the thesis's pixel counts (SPEC.md Table 4.8), after checking that
// both devices produce the same image.  Without a CUDA device it says so and
// exits 0 (the table needs a GPU; scripts/device-check.sh runs it on one).
// Runs on: host + GPU.
//
// It runs on a bare device machine, so it links no third-party library beyond
// TBB: the dense and octree views come from their backends (neither needs
// one), the NanoVDB view from a grid built by NanoVDB's own GridBuilder from
// the same voxels (vdb/nanovdb_grid.h) — the vdb backend's view type and
// traversal, without OpenVDB's conversion.
//
// Usage: bench_gpu [--quick] [--threads N] [--res R]
#include "bench_results.h"

#include "vdbvox/base/system.h"
#include "vdbvox/cuda/cuda_renderer.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/vdb/nanovdb_grid.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/volume/registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

using namespace vdbvox;

int main(int argc, char** argv)
{
    registerOctreeBackend(BackendRegistry::global());
    bench::Results results("bench_gpu", argc, argv);
    std::string reason;
    if (!CudaRenderer::deviceAvailable(&reason)) {
        results.skipped("bench_gpu", reason); // the report says so instead of leaving E4 out
        return results.finish();
    }
    const bool quick = results.quick();
    int threads = hardwareThreads(), res = quick ? 128 : 512;
    for (int i = 1; i + 1 < argc; ++i) {
        if (std::string(argv[i]) == "--threads") threads = std::atoi(argv[i + 1]);
        if (std::string(argv[i]) == "--res") res = std::atoi(argv[i + 1]);
    }
    std::printf("gpu: %s\n", CudaRenderer::deviceName().c_str());
    results.setting("gpu", CudaRenderer::deviceName());
    results.setting("cpu_threads", (long long)threads);
    results.setting("resolution", (long long)res);

    const Transform xform(2.0 / res, DVec3(-1.0));
    const CoordBBox extent = CoordBBox::fromDim(res, res, res);
    DenseVolume staging(extent, xform);
    generateInto(staging, *makeShape("torus", {}), Rgba8(230, 140, 60, 255));
    generateInto(staging, *makeShape("torus", parseShapeParams("minor=" + std::to_string(0.25 - 1.5 * 2.0 / res))),
                 Rgba8(0, 0, 0, 0));
    generateInto(staging, *makeShape("sphere", parseShapeParams("radius=0.3")), Rgba8(70, 130, 220, 255));
    std::printf("scene: torus shell + ball at %d^3, %llu voxels; first hit, 1 light; CPU %d threads\n", res,
                static_cast<unsigned long long>(staging.activeVoxelCount()), threads);
    results.setting("scene", "torus shell + ball");
    results.setting("voxels", (long long)staging.activeVoxelCount());

    const int sizes[][2] = {{320, 240}, {640, 480}, {800, 600}, {1024, 768}, {1600, 1200}, {1920, 1080}, {3840, 2160}};
    bench::Table& table =
        results.table("cpu_cuda", "first-hit render per backend and image size, CPU vs CUDA",
                      {"backend", "pixels", "cpu_ms", "cuda_ms", "speedup", "grays_per_s", "upload_ms"});
    // The three views of the same voxels.
    std::unique_ptr<Volume> octree = convertVolume(staging, BackendRegistry::global().require("octree"));
    const NanoVdbGrid nanovdb = NanoVdbGrid::build(staging);
    results.setting("nanovdb_grid", "built by NanoVDB's GridBuilder from the same voxels (no OpenVDB on the device)");
    const std::pair<std::string, VolumeView> views[] = {
        {"dense", staging.view()}, {"octree", octree->view()}, {"nanovdb", nanovdb.view()}};
    for (const auto& [name, view] : views) {
        for (const auto& wh : sizes) {
            if (quick && wh[0] > 800) break;
            RenderSettings s;
            s.camera = autoFrameCamera(staging.worldBounds(), wh[0], wh[1], 45.0);
            s.lights = {autoLight(staging.worldBounds(), s.camera)};
            s.threads = threads;
            RenderResult cpu, gpu;
            const bench::Timing cpuT =
                bench::measure([&] { cpu = CpuRenderer().render(view, xform, s); }, 1, quick ? 2 : 3);
            // CudaRenderer times its own frame with CUDA events after a warm-up frame.
            std::vector<double> gpuMs;
            for (int r = 0; r < (quick ? 3 : 7); ++r) {
                gpu = CudaRenderer().render(view, xform, s);
                gpuMs.push_back(gpu.renderMilliseconds);
            }
            std::sort(gpuMs.begin(), gpuMs.end());
            size_t coverage = 0;
            double maxDiff = 0.0;
            for (size_t i = 0; i < cpu.image.pixels().size(); ++i) {
                const Vec4 a = cpu.image.pixels()[i], b = gpu.image.pixels()[i];
                if (a.w != b.w) ++coverage;
                else
                    for (int c = 0; c < 3; ++c) maxDiff = std::max(maxDiff, double(std::abs(a[c] - b[c])));
            }
            bench::require(coverage <= cpu.image.pixels().size() / 1000 && maxDiff < 2e-3,
                           name + ": CPU and CUDA images differ");
            const double ms = gpuMs[gpuMs.size() / 2];
            table.row({name, (long long)(wh[0] * wh[1]), cpuT.medianMs, ms, cpuT.medianMs / ms,
                       double(gpu.rays) / (ms * 1e-3) * 1e-9, gpu.uploadMilliseconds});
        }
    }
    std::printf("\nchecks passed: CPU and CUDA images agree (coverage within 0.1%%, colour within 2e-3)\n");
    return results.finish();
}
