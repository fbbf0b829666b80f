// bench_grid.cpp — SPEC.md Tables 4.5-4.7 (experiment E3): first-hit render
// time over image sizes from 76,800 to 8,294,400 pixels (Table 4.5's sizes,
// plus 720p and 4K) x threads 1..N, per
// backend (octree, vdb/NanoVDB; octree-single: the octree with its first-hit
// rays one at a time instead of in SIMD packets) and for the Embree polygon baseline (embree1:
// rtcIntersect1 single rays; embree16: rtcIntersect16 coherent packets), on the
// bunny voxelized at 512^3; Mrays/s and parallel efficiency (T1 / (N TN)).
// Then, at 1920x1080, first hit, first hit with shadows and accumulate per
// renderer and thread count.  The voxel backends must render identical images
// before any time prints, and every image must not depend on the thread count.
// The dense baseline joins where its array fits.
// Runs on: host.   Usage: bench_grid DATA_DIR [--quick]
#include "bench_results.h"

#include "backends.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/base/system.h"
#include "vdbvox/base/memory_budget.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>

using namespace vdbvox;

int main(int argc, char** argv)
{
    registerAllBackends();
    bench::Results results("bench_grid", argc, argv);
    const std::string path = bench::sharedMeshPath(argc, argv, "bench_grid", "bunny/bun_zipper.ply");
    if (!bench::fileExists(path)) return results.skip(path + " is not present");
    const bool quick = results.quick();
    const int res = quick ? 128 : 512, reps = quick ? 1 : 3;
    struct Size {
        int w, h;
    };
    const std::vector<Size> sizes =
        quick ? std::vector<Size>{{320, 240}, {640, 480}}
              : std::vector<Size>{{320, 240},  {640, 480},   {800, 600},   {1024, 768},
                                  {1280, 720}, {1600, 1200}, {1920, 1080}, {3840, 2160}}; // Table 4.5's and 720p
    const int maxThreads = hardwareThreads();
    std::vector<int> threadCounts;
    for (int t = 1; t <= maxThreads; t *= 2) threadCounts.push_back(t);
    if (threadCounts.back() != maxThreads) threadCounts.push_back(maxThreads);

    const Mesh mesh = loadMesh(path);
    const GridPlacement grid = placeGrid(mesh, res);
    const VoxelRecords voxels = voxelizeSurface(mesh, grid);
    std::printf(
        "scene: bun_zipper.ply at %d^3 (%zu voxels) and as %zu triangles; first hit, 1 light, camera framing the "
        "bunny; median of %d after 1 warm-up\n",
        res, voxels.size(), mesh.triangles.size(), reps);
    results.setting("mesh", "bun_zipper.ply");
    results.setting("resolution", (long long)res);
    results.setting("voxels", (long long)voxels.size());
    results.setting("triangles", (long long)mesh.triangles.size());
    results.setting("repetitions", (long long)reps);
    bench::Table& sizeTable = results.table(
        "pixels_threads", "render time per image size and thread count (first hit, 1 light); efficiency = T1 / (N TN)",
        {"renderer", "pixels", "size", "threads", "ms", "spread_pct", "mrays_per_s", "efficiency_pct"});

    std::map<std::string, std::unique_ptr<Volume>> volumes;
    // The dense baseline where it fits (4 bytes x res^3: 512^3 is 512 MiB).
    const bool withDense = uint64_t(grid.extent.volume()) * 4 <= MemoryBudget::process().limitBytes / 2;
    std::vector<std::string> voxelRenderers = {"octree", "vdb"};
    if (withDense) voxelRenderers.push_back("dense");
    else results.skipped("dense", "the dense array does not fit in half the memory budget");
    for (const std::string& name : voxelRenderers) {
        auto v = BackendRegistry::global().require(name).create(grid.extent, grid.xform);
        v->insertBatch(voxels.data(), voxels.size());
        v->activeVoxelCount();
        v->view(); // the NanoVDB copy is built before timing
        volumes[name] = std::move(v);
    }
    const EmbreeRenderer embree(mesh);
    const WorldBox box = volumes["octree"]->worldBounds();
    const DVec3 lo = box.lo, hi = box.hi;
    for (const Size& size : sizes) {
        RenderSettings s;
        s.camera = autoFrameCamera({lo, hi}, size.w, size.h, 40.0);
        s.lights = {autoLight({lo, hi}, s.camera)};
        std::vector<Vec4> reference;
        std::vector<std::string> renderers = voxelRenderers;
        // octree-single: the octree's first-hit rays one at a time (--simd
        // off), measured right after its default SIMD lanes so that the
        // machine's drift between the two stays small.
        renderers.insert(renderers.begin() + 1, "octree-single");
        renderers.insert(renderers.end(), {"embree1", "embree16"});
        for (const std::string& renderer : renderers) {
            double single = 0.0;
            s.simd = renderer == "octree-single" ? RaySimd::Off : RaySimd::Auto;
            const std::string volume = renderer == "octree-single" ? "octree" : renderer;
            for (int threads : threadCounts) {
                s.threads = threads;
                RenderResult r;
                const bench::Timing t = bench::measure(
                    [&] {
                        if (renderer == "embree1") r = embree.render(s, EmbreeApi::Single);
                        else if (renderer == "embree16") r = embree.render(s, EmbreeApi::Packet16);
                        else r = CpuRenderer().render(volumes[volume]->view(), volumes[volume]->transform(), s);
                    },
                    1, reps);
                if (renderer.rfind("embree", 0) != 0) {
                    if (reference.empty()) reference = r.image.pixels();
                    bench::require(r.image.pixels() == reference, renderer + " image differs from the octree's");
                }
                if (threads == 1) single = t.medianMs;
                const double pixels = double(size.w) * size.h;
                sizeTable.row({renderer, (long long)pixels, std::to_string(size.w) + "x" + std::to_string(size.h),
                               (long long)threads, t.medianMs, t.spreadPercent(), pixels / (t.medianMs * 1e3),
                               100.0 * single / (threads * t.medianMs)});
            }
        }
    }

    // Tables 4.6/4.7: the modes at one size (1920x1080; quick: 320x240).
    const Size modeSize = quick ? Size{320, 240} : Size{1920, 1080};
    bench::Table& modes = results.table(
        "modes",
        "render modes at " + std::to_string(modeSize.w) + "x" + std::to_string(modeSize.h) + " per thread count",
        {"renderer", "mode", "threads", "ms", "spread_pct", "mrays_per_s", "efficiency_pct"});
    RenderSettings s;
    s.camera = autoFrameCamera({lo, hi}, modeSize.w, modeSize.h, 40.0);
    s.lights = {autoLight({lo, hi}, s.camera)};
    struct Mode {
        const char* name;
        RenderMode mode;
        bool shadows;
    };
    for (const Mode mode : {Mode{"first", RenderMode::First, false}, Mode{"first+shadows", RenderMode::First, true},
                            Mode{"accumulate", RenderMode::Accumulate, false}}) {
        s.mode = mode.mode;
        s.shadows = mode.shadows;
        std::vector<std::string> renderers = voxelRenderers;
        renderers.push_back("embree16");
        for (const std::string& renderer : renderers) {
            if (renderer == "embree16" && mode.mode != RenderMode::First) continue; // polygons have no accumulate
            double single = 0.0;
            std::vector<Vec4> reference;
            for (int threads : threadCounts) {
                s.threads = threads;
                RenderResult r;
                const bench::Timing t = bench::measure(
                    [&] {
                        r = renderer == "embree16"
                                ? embree.render(s, EmbreeApi::Packet16)
                                : CpuRenderer().render(volumes[renderer]->view(), volumes[renderer]->transform(), s);
                    },
                    1, reps);
                if (reference.empty()) reference = r.image.pixels();
                bench::require(r.image.pixels() == reference, renderer + ": the image depends on the thread count");
                if (threads == 1) single = t.medianMs;
                const double pixels = double(modeSize.w) * modeSize.h;
                modes.row({renderer, std::string(mode.name), (long long)threads, t.medianMs, t.spreadPercent(),
                           pixels / (t.medianMs * 1e3), 100.0 * single / (threads * t.medianMs)});
            }
        }
    }

    // The headline comparison, head to head: at the modes' size on all
    // threads, one frame of every way per round and the median of the
    // rounds, so that the machine's drift (the tables above measure one
    // renderer after another, minutes apart) falls on the octree and Embree
    // alike.  The report's voxels-against-polygons targets read this table.
    bench::Table& duel =
        results.table("head_to_head",
                      "octree against Embree at " + std::to_string(modeSize.w) + "x" + std::to_string(modeSize.h) +
                          ", " + std::to_string(maxThreads) + " threads, frames interleaved (one of each per round)",
                      {"renderer", "mode", "threads", "ms", "spread_pct", "rounds"});
    {
        struct Way {
            std::string renderer, mode;
            RenderSettings settings;
            RenderResult result;
        };
        std::vector<Way> ways;
        for (const bool shadows : {false, true}) {
            RenderSettings w = s;
            w.mode = RenderMode::First;
            w.shadows = shadows;
            w.threads = maxThreads;
            const std::string mode = shadows ? "first+shadows" : "first";
            // octree-avx2: the eight-lane copy beside the default sixteen,
            // where the CPU has AVX-512 (else the default is that copy).
            for (const std::string renderer : {"octree", "octree-avx2", "octree-single", "embree1", "embree16"}) {
                if (shadows && renderer != "octree" && renderer != "octree-avx2" && renderer != "embree16") continue;
                if (renderer == "octree-avx2" && !cpuHasAvx512()) continue;
                w.simd = renderer == "octree-single" ? RaySimd::Off
                         : renderer == "octree-avx2" ? RaySimd::Avx2
                                                     : RaySimd::Auto;
                ways.push_back({renderer, mode, w, {}});
            }
        }
        std::vector<std::function<void()>> frames;
        for (Way& w : ways)
            frames.push_back([&w, &embree, &volumes] {
                const RenderSettings& ws = w.settings;
                if (w.renderer == "embree1") w.result = embree.render(ws, EmbreeApi::Single);
                else if (w.renderer == "embree16") w.result = embree.render(ws, EmbreeApi::Packet16);
                else w.result = CpuRenderer().render(volumes["octree"]->view(), volumes["octree"]->transform(), ws);
            });
        const int rounds = quick ? 1 : 9;
        const std::vector<bench::Timing> t = bench::measureInterleaved(frames, 1, rounds);
        // The octree's walks agree, and every frame shows the bunny.
        for (const Way& w : ways) {
            if (w.renderer.rfind("octree-", 0) == 0) {
                const auto same = std::find_if(
                    ways.begin(), ways.end(), [&](const Way& o) { return o.renderer == "octree" && o.mode == w.mode; });
                bench::require(same->result.image.pixels() == w.result.image.pixels(),
                               w.renderer + "'s head-to-head frame (" + w.mode + ") differs from the octree's");
            }
            size_t covered = 0;
            for (const Vec4& p : w.result.image.pixels()) covered += p.w > 0.0f ? 1 : 0;
            bench::require(covered > w.result.image.pixels().size() / 50,
                           w.renderer + " " + w.mode + ": the head-to-head frame shows no bunny");
        }
        results.setting("octree_traversal", ways[0].result.traversal);
        for (size_t i = 0; i < ways.size(); ++i)
            duel.row({ways[i].renderer, ways[i].mode, (long long)maxThreads, t[i].medianMs, t[i].spreadPercent(),
                      (long long)rounds});
    }
    return results.finish();
}
