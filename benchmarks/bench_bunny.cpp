// bench_bunny.cpp — the thesis's experiments on the Stanford bunny
// (bun_zipper.ply, 69,451 triangles; SPEC.md Tables 4.3/4.4 and the octree and
// OpenVDB issues' targets): per resolution, voxelize time and voxel count, and
// per backend the build time from the voxel batch, memory, bytes per voxel and
// first-hit render time at 1920x1080 on 2 threads (plus shadows at 512^3).
// All backends must render the identical image, with and without shadows,
// before any figure is printed.
// Runs on: host.   Usage: bench_bunny DATA_DIR [--quick] [--res 512,1024]
#include "bench_results.h"

#include "backends.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/render/framing.h"

#include <cstdio>
#include <filesystem>
#include <memory>

using namespace vdbvox;

namespace {

/// Pixels a shadowed frame shows darker than the same frame lit without
/// shadow rays; a shadow never brightens a pixel nor changes its coverage.
size_t shadowedPixelCount(const std::vector<Vec4>& lit, const std::vector<Vec4>& shadowed, const std::string& who)
{
    bench::require(lit.size() == shadowed.size(), who + ": the shadowed frame has another size");
    size_t darker = 0;
    for (size_t i = 0; i < lit.size(); ++i) {
        const Vec4 d = shadowed[i] - lit[i];
        bench::require(d.w == 0.0f, who + ": shadows changed a pixel's coverage");
        bench::require(d.x <= 1e-6f && d.y <= 1e-6f && d.z <= 1e-6f, who + ": shadows brightened a pixel");
        darker += d.x < -1e-3f || d.y < -1e-3f || d.z < -1e-3f ? 1 : 0;
    }
    return darker;
}

} // namespace

int main(int argc, char** argv)
{
    registerAllBackends();
    bench::Results results("bench_bunny", argc, argv);
    const std::string path = bench::sharedMeshPath(argc, argv, "bench_bunny", "bunny/bun_zipper.ply");
    if (!bench::fileExists(path)) return results.skip(path + " is not present");
    const bool quick = results.quick();
    const std::vector<int> resolutions = bench::resolutionsArgument(
        argc, argv, quick ? std::vector<int>{64, 128} : std::vector<int>{128, 256, 384, 512, 768, 1024, 2048});
    const int width = quick ? 320 : 1920, height = quick ? 180 : 1080, threads = 2, reps = quick ? 3 : 5;
    const Mesh mesh = loadMesh(path);
    std::printf("mesh: bun_zipper.ply, %zu triangles; conservative surface voxels; render %dx%d first hit, 1 light, "
                "%d threads; median of %d after 1 warm-up\n",
                mesh.triangles.size(), width, height, threads, reps);
    results.setting("mesh", "bun_zipper.ply");
    results.setting("triangles", (long long)mesh.triangles.size());
    results.setting("image", std::to_string(width) + "x" + std::to_string(height));
    results.setting("threads", (long long)threads);
    results.setting("repetitions", (long long)reps);
    bench::Table& table = results.table(
        "resolution", "per resolution: voxelize, then per backend build / memory / first-hit render (shadows at 512)",
        {"res", "voxels", "voxelize_ms", "backend", "build_ms", "build_spread_pct", "memory_bytes", "bytes_per_voxel",
         "render_ms", "render_spread_pct", "shadows_ms", "walk_only_render_ms", "acceleration_bytes"});
    size_t voxelShadowed = 0; // pixels the last shadowed resolution's shadows darken
    for (int res : resolutions) {
        const GridPlacement grid = placeGrid(mesh, res);
        VoxelRecords voxels;
        const bench::Timing vox =
            bench::measure([&] { voxels = voxelizeSurface(mesh, grid, nullptr, threads); }, 1, reps);
        RenderSettings s;
        std::vector<Vec4> reference, shadowReference;
        for (const std::string& name : BackendRegistry::global().names()) {
            if (name == "dense" && res > 512) continue; // 4 bytes x res^3: the baseline stops fitting
            const BackendEntry& backend = BackendRegistry::global().require(name);
            std::unique_ptr<Volume> volume;
            const bench::Timing build = bench::measure(
                [&] {
                    volume = backend.create(grid.extent, grid.xform);
                    volume->insertBatch(voxels.data(), voxels.size());
                    volume->activeVoxelCount();
                },
                1, reps);
            bench::require(volume->activeVoxelCount() == voxels.size(), name + " lost voxels");
            if (reference.empty()) {
                s.camera = autoFrameCamera(volume->worldBounds(), width, height, 40.0);
                s.lights = {autoLight(volume->worldBounds(), s.camera)};
                s.threads = threads;
            }
            RenderResult r;
            s.shadows = false;
            const bench::Timing render =
                bench::measure([&] { r = CpuRenderer().render(volume->view(), volume->transform(), s); }, 1, reps);
            if (reference.empty()) reference = r.image.pixels();
            bench::require(r.image.pixels() == reference, name + " image differs");
            const uint64_t accelerationBytes = r.skipGridBytes + r.brickBytes + r.startDepthBytes;
            // The structure's own walk, without the per-frame acceleration
            // (same image: checked).
            bench::Cell walkOnly;
            if (accelerationBytes > 0) {
                s.acceleration = false;
                walkOnly =
                    bench::measure([&] { r = CpuRenderer().render(volume->view(), volume->transform(), s); }, 1, reps)
                        .medianMs;
                bench::require(r.image.pixels() == reference, name + " image without acceleration differs");
                s.acceleration = true;
            }
            double shadowMs = 0.0;
            if (res == 512 || quick) {
                s.shadows = true;
                shadowMs =
                    bench::measure([&] { r = CpuRenderer().render(volume->view(), volume->transform(), s); }, 1, reps)
                        .medianMs;
                if (shadowReference.empty()) {
                    shadowReference = r.image.pixels();
                    voxelShadowed = shadowedPixelCount(reference, shadowReference, name);
                    std::printf("res %d: shadows darken %zu pixels\n", res, voxelShadowed);
                    bench::require(voxelShadowed > size_t(width) * size_t(height) / 1000,
                                   name + ": the shadowed frame shows (almost) no shadow");
                }
                bench::require(r.image.pixels() == shadowReference, name + " shadowed image differs");
            }
            table.row({(long long)res, (long long)voxels.size(), vox.medianMs, name, build.medianMs,
                       build.spreadPercent(), (long long)volume->memoryBytes(),
                       double(volume->memoryBytes()) / double(voxels.size()), render.medianMs, render.spreadPercent(),
                       shadowMs > 0.0 ? bench::Cell(shadowMs) : bench::Cell(), walkOnly,
                       accelerationBytes > 0 ? bench::Cell((long long)accelerationBytes) : bench::Cell()});
        }
    }
    // The polygon baseline with the same framing (the mesh's own bounds).
    {
        DVec3 lo, hi;
        mesh.bounds(lo, hi);
        RenderSettings s;
        s.camera = autoFrameCamera({lo, hi}, width, height, 40.0);
        s.lights = {autoLight({lo, hi}, s.camera)};
        s.threads = threads;
        const EmbreeRenderer embree(mesh);
        RenderResult r;
        const bench::Timing t = bench::measure([&] { r = embree.render(s); }, 1, reps);
        size_t covered = 0;
        for (const Vec4& p : r.image.pixels()) covered += p.w > 0.0f ? 1 : 0;
        bench::require(covered > size_t(width) * size_t(height) / 20, "the Embree image shows no bunny");
        const std::vector<Vec4> lit = r.image.pixels();
        s.shadows = true;
        const bench::Timing ts = bench::measure([&] { r = embree.render(s); }, 1, reps);
        // The voxels' shadows darken at least half as many pixels as the
        // polygons' (a broken shadow walk would darken none).  Far more, with
        // face normals: a staircase of cubes lit at a grazing angle shadows
        // its own steps (bunny 512^3, 1080p: 12,460 pixels against the
        // polygons' 964; with stored normals and contours, 1,349).
        const size_t embreeShadowed = shadowedPixelCount(lit, r.image.pixels(), "embree");
        std::printf("embree: shadows darken %zu pixels (voxels, last resolution: %zu)\n", embreeShadowed,
                    voxelShadowed);
        bench::require(embreeShadowed > 0, "the Embree frame with shadows shows no shadow");
        if (voxelShadowed > 0)
            bench::require(voxelShadowed >= embreeShadowed / 2,
                           "the voxels' shadows cover " + std::to_string(voxelShadowed) + " pixels, the polygons' " +
                               std::to_string(embreeShadowed));
        results
            .table("embree", "the polygon baseline on the source mesh, same framing (Embree, default API)",
                   {"triangles", "api", "bvh_build_ms", "render_ms", "render_spread_pct", "shadows_ms"})
            .row({(long long)mesh.triangles.size(), std::string(embreeApiName(EmbreeApi::Packet16)),
                  embree.buildMilliseconds(), t.medianMs, t.spreadPercent(), ts.medianMs});
    }
    std::printf("\nchecks passed: every backend holds every voxel and renders the identical image, with and without "
                "shadows, whose shadows darken pixels and brighten none\n");
    return results.finish();
}
