// bench_dag.cpp — the sparse voxel DAG against the MX octree and OpenVDB
// (issue 24): bits per voxel of geometry and colour over resolutions of the
// bunny's surface, the build from the octree, a 1080p first-hit render of
// both, and the colours of coloured models (MagicaVoxel scenes) compressed.
// Every DAG is checked against its octree (voxel count; identical image)
// before a figure is printed.
// Runs on: host.   Usage: bench_dag DATA_DIR [--quick] [--res 256,512]
#include "bench_results.h"

#include "backends.h"

#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/volume/registry.h"

#include <cstdio>
#include <filesystem>
#include <memory>

using namespace vdbvox;

namespace {

/// The bunny's conservative surface at `res`, built into the octree chunk
/// by chunk (cubes of 1024^3, as `vdbvox convert` builds big surfaces).
std::unique_ptr<OctreeVolume> surfaceOctree(const Mesh& mesh, int res, int threads)
{
    const GridPlacement grid = placeGrid(mesh, res);
    const int chunkLevel = 10;
    const SurfaceChunks chunks(mesh, grid, int64_t(1) << chunkLevel);
    return OctreeVolume::buildByChunks(grid.extent, grid.xform, chunkLevel,
                                       [&](const CoordBBox& box, VoxelRecords& out) {
                                           out = chunks.voxelize(box, threads, SurfaceMode::Conservative);
                                       });
}

} // namespace

int main(int argc, char** argv)
{
    registerAllBackends();
    bench::Results results("bench_dag", argc, argv);
    const std::string path = bench::sharedMeshPath(argc, argv, "bench_dag", "bunny/bun_zipper.ply");
    if (!bench::fileExists(path)) return results.skip(path + " is not present");
    const bool quick = results.quick();
    const std::vector<int> resolutions = bench::resolutionsArgument(
        argc, argv, quick ? std::vector<int>{64, 128} : std::vector<int>{256, 512, 1024, 2048, 4096, 8192});
    const int width = quick ? 320 : 1920, height = quick ? 180 : 1080, threads = 2, reps = quick ? 3 : 5;
    // OpenVDB's tree costs ~35 B per surface voxel and its conversion
    // several times that while it runs: measured up to 2048^3.
    const int vdbLimit = 2048;
    const Mesh mesh = loadMesh(path);
    std::printf("mesh: bun_zipper.ply; conservative surface; one colour; render %dx%d first hit, %d threads; median "
                "of %d after 1 warm-up\n",
                width, height, threads, reps);
    results.setting("mesh", "bun_zipper.ply");
    results.setting("image", std::to_string(width) + "x" + std::to_string(height));
    results.setting("threads", (long long)threads);
    results.setting("repetitions", (long long)reps);
    results.setting("vdb_limit", (long long)vdbLimit);
    bench::Table& table = results.table(
        "dag", "per resolution: octree, DAG (from the octree) and OpenVDB bits per voxel; build; first-hit render",
        {"res", "voxels", "octree_bytes", "octree_bits_per_voxel", "dag_bytes", "dag_geometry_bits_per_voxel",
         "dag_colour_bits_per_voxel", "dag_bytes_per_voxel", "vdb_bits_per_voxel", "nodes_before_sharing",
         "nodes_after_sharing", "octree_build_ms", "dag_from_octree_ms", "dag_build_ratio", "octree_render_ms",
         "dag_render_ms", "dag_render_ratio"});
    for (int res : resolutions) {
        std::unique_ptr<OctreeVolume> tree;
        const bench::Timing build =
            bench::measure([&] { tree = surfaceOctree(mesh, res, threads); }, 0, res >= 4096 ? 1 : reps);
        const uint64_t voxels = tree->activeVoxelCount();
        std::unique_ptr<DagVolume> dag;
        const bench::Timing convert =
            bench::measure([&] { dag = DagVolume::fromOctree(*tree); }, 0, res >= 4096 ? 1 : reps);
        bench::require(dag->activeVoxelCount() == voxels, "the DAG lost voxels");
        const DagHeader h = dag->dagView().header;
        uint64_t before = 0, after = 0;
        for (int L = kDagMinDepth; L <= int(h.depth); ++L) {
            before += h.levels[L].instances;
            after += h.levels[L].nodeCount;
        }
        RenderSettings s;
        s.camera = autoFrameCamera(tree->worldBounds(), width, height, 40.0);
        s.lights = {autoLight(tree->worldBounds(), s.camera)};
        s.threads = threads;
        RenderResult a, b;
        const bench::Timing renderTree =
            bench::measure([&] { a = CpuRenderer().render(tree->view(), tree->transform(), s); }, 1, reps);
        const bench::Timing renderDag =
            bench::measure([&] { b = CpuRenderer().render(dag->view(), dag->transform(), s); }, 1, reps);
        bench::require(a.image.pixels() == b.image.pixels(), "the DAG's image differs from the octree's");
        bench::Cell vdbBits;
        if (res <= vdbLimit) {
            const auto vdb = convertVolume(*tree, BackendRegistry::global().require("vdb"));
            bench::require(vdb->activeVoxelCount() == voxels, "OpenVDB lost voxels");
            vdbBits = 8.0 * double(vdb->memoryBytes()) / double(voxels);
        }
        const double v = double(voxels);
        table.row({(long long)res, (long long)voxels, (long long)tree->memoryBytes(),
                   8.0 * double(tree->memoryBytes()) / v, (long long)dag->memoryBytes(),
                   8.0 * double(dag->geometryBytes()) / v, 8.0 * double(dag->colourBytes()) / v,
                   double(dag->memoryBytes()) / v, vdbBits, (long long)before, (long long)after, build.medianMs,
                   convert.medianMs, (build.medianMs + convert.medianMs) / build.medianMs, renderTree.medianMs,
                   renderDag.medianMs, renderDag.medianMs / renderTree.medianMs});
    }

    // Coloured models: the MagicaVoxel scenes (../shared/data has no
    // vertex-coloured or textured mesh with more than one colour).
    bench::Table& colours = results.table(
        "dag_colours", "coloured models (MagicaVoxel .vox): the DAG's colour bits per voxel, lossless (raw: 32)",
        {"model", "voxels", "palette_colours", "dag_colour_bits_per_voxel", "dag_geometry_bits_per_voxel",
         "octree_bits_per_voxel"});
    const std::filesystem::path vox = std::filesystem::path(argv[1]) / "vox";
    for (const char* model : {"opengametools/doom.vox", "monument/monu10.vox", "character/chr_knight.vox",
                              "anim/deer.vox", "opengametools/test_groups.vox"}) {
        const std::string file = (vox / model).string();
        if (!bench::fileExists(file)) {
            std::printf("%s: not present, skipped\n", file.c_str());
            continue;
        }
        const auto loaded = BackendRegistry::global().open(file);
        const auto tree = convertVolume(*loaded, BackendRegistry::global().require("octree"));
        const auto dag = convertVolume(*tree, BackendRegistry::global().require("dag"));
        const auto& d = dynamic_cast<const DagVolume&>(*dag);
        const uint64_t voxels = d.activeVoxelCount();
        bench::require(voxels == loaded->activeVoxelCount(), std::string(model) + ": the DAG lost voxels");
        bool same = true;
        loaded->forEachActive([&](const Coord& c, Rgba8 value) { same = same && d.getVoxel(c) == value; });
        bench::require(same, std::string(model) + ": a colour changed");
        colours.row({std::string(model), (long long)voxels, (long long)d.dagView().header.colours.paletteCount,
                     8.0 * double(d.colourBytes()) / double(voxels), 8.0 * double(d.geometryBytes()) / double(voxels),
                     8.0 * double(tree->memoryBytes()) / double(voxels)});
    }
    return results.finish();
}
