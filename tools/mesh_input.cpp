// mesh_input.cpp — mesh files voxelized for the tool's commands (host).
#include "mesh_input.h"
#include "cli_util.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/point_cloud.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/winding_number.h"
#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/volume/volume.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <cstdio>

namespace vdbvox::cli {

std::unique_ptr<Volume> voxelizeMeshFile(const std::string& path, const MeshVoxelizeOptions& o,
                                         const BackendEntry& target, Statistics& stages)
{
    Stopwatch sw;
    const Mesh mesh = loadMesh(path);
    stages.add("load_ms", sw.milliseconds());
    for (const std::string& w : mesh.warnings) std::fprintf(stderr, "vdbvox: warning: %s\n", w.c_str());
    return voxelizeMesh(mesh, path, o, target, stages);
}

/// Surface voxels per slab of a streamed voxelization: 8 Mi records (about
/// 400 MB of staged hits and records per slab).
constexpr uint64_t kSlabVoxels = uint64_t(1) << 23;

/// Place the grid, check the memory, voxelize, build the target.  `path`
/// is the label every message starts with.
std::unique_ptr<Volume> voxelizeMesh(const Mesh& mesh, const std::string& path, const MeshVoxelizeOptions& o,
                                     const BackendEntry& target, Statistics& stages)
{
    Stopwatch sw;
    GridPlacement grid;
    try {
        grid = placeGrid(mesh, o.res, o.voxelSize, o.padding);
    } catch (const UsageError&) {
        throw;
    } catch (const Error& e) {
        throw Error(path + ": " + e.what());
    }
    // Surface voxels scale with the grid's area; 16 B each while staged.
    const double area = double(grid.extent.dim(0)) * double(grid.extent.dim(1)) +
                        double(grid.extent.dim(1)) * double(grid.extent.dim(2)) +
                        double(grid.extent.dim(0)) * double(grid.extent.dim(2));
    // The winding path adds its hierarchy and the repair's copy of the soup.
    const uint64_t windingBytes = o.solid.empty() || o.solid == "exact"
                                      ? 0
                                      : uint64_t(WindingNumber::estimateBytes(
                                            mesh.isPointCloud() ? mesh.positions.size() : mesh.triangles.size()));
    // Big surfaces stream: into the octree chunk by chunk (below: each cube
    // built into its own subtree, no merge), into other backends slab by slab
    // (voxelizeSurfaceInto: slower, the backend merges edits into a growing
    // volume several times) when the one pass would not fit the memory
    // limit; --stream forces either.
    const bool solid = !o.solid.empty();
    const uint64_t surfaceVoxels = uint64_t(area * 2.0);
    const MemoryBudget budget = memoryBudget(o.maxMemory);
    const uint64_t onePass = surfaceVoxels * 48 + target.estimateBytes(grid.extent, surfaceVoxels);
    const bool surface = !solid && !mesh.isPointCloud();
    const bool big = surfaceVoxels > 2 * kSlabVoxels;
    // The DAG is built from an octree's cells, so it streams through one.
    const std::string& storageName = storageBackend(target).name;
    const bool chunked =
        surface && (storageName == OctreeVolume::kName || storageName == DagVolume::kName) && (o.stream || big);
    const bool streamed =
        surface && (chunked || o.stream || (big && budget.limitBytes != 0 && onePass > budget.limitBytes));
    // The chunked build works on one cube per thread at a time and holds the
    // finished subtrees, which move into the assembled buffer part by part:
    // about one tree of at most 8 B per voxel.
    const uint64_t threads = o.threads > 0 ? uint64_t(o.threads) : std::max(1u, std::thread::hardware_concurrency());
    const uint64_t staged = chunked ? kSlabVoxels * threads : streamed ? kSlabVoxels : surfaceVoxels;
    const uint64_t structure = chunked ? 8 * surfaceVoxels + 4096 : target.estimateBytes(grid.extent, surfaceVoxels);
    // Stored normals: a record per surface voxel, and the field's sort.
    const uint64_t normalBytes = o.storeNormals ? 36 * surfaceVoxels : 0;
    budget.require(
        staged * 48 + windingBytes + structure + normalBytes,
        detail::concat(path, ": voxelizing at ", grid.extent.dim(0), "x", grid.extent.dim(1), "x", grid.extent.dim(2)));
    VoxelizeStats vs;
    if (solid && o.thin) throw UsageError("--thin is a surface mode; --solid fills the interior: choose one");
    VoxelRecords voxels;
    std::vector<NormalRecord> normals;
    std::unique_ptr<Volume> volume;
    uint64_t voxelCount = 0;
    try {
        if (mesh.isPointCloud()) {
            if (o.thin) throw UsageError("--thin is a mode for triangle surfaces; " + path + " is a point cloud");
            if (o.solid == "exact")
                throw UsageError(path + " is a point cloud (vertices, no faces): --solid=exact needs a closed mesh; "
                                        "--solid decides a cloud's inside by the winding number of its normals");
            if (solid) {
                SolidReport report;
                voxels = voxelizePointsSolid(mesh, grid, &vs, o.threads, &report);
                std::fprintf(stderr, "vdbvox: %s: %s\n", path.c_str(), report.reason.c_str());
                stages.add("solid_method", "winding");
                stages.add("solid_reason", report.reason);
                stages.add("winding_evaluations", report.evaluations);
                stages.add("evaluations_per_solid_voxel",
                           voxels.empty() ? 0.0 : double(report.evaluations) / double(voxels.size()));
            } else {
                voxels = voxelizePoints(mesh, grid, &vs, o.threads);
            }
            stages.add("points", uint64_t(mesh.positions.size()));
        } else if (solid) {
            const SolidMethod method = o.solid == "exact"     ? SolidMethod::Exact
                                       : o.solid == "winding" ? SolidMethod::Winding
                                                              : SolidMethod::Auto;
            SolidReport report;
            const SolidRuns runs = voxelizeSolidRuns(mesh, grid, &vs, o.threads, method, &report);
            const uint64_t solidVoxels = runs.voxelCount();
            std::fprintf(stderr, "vdbvox: %s: %s\n", path.c_str(), report.reason.c_str());
            stages.add("solid_runs", runs.runCount());
            // The runs grow with the surface, the voxels with the volume:
            // a big solid reaches its backend a box at a time (cubes of
            // 128^3 into the octree, each built into its subtree; slabs of
            // x into the others), never as one list of voxels.
            const bool octreeLike = storageName == OctreeVolume::kName || storageName == DagVolume::kName;
            const uint64_t structureBytes = octreeLike ? 8 * (surfaceVoxels + solidVoxels / 64) + 4096
                                                       : target.estimateBytes(grid.extent, solidVoxels);
            const bool boxed = o.stream || solidVoxels > 2 * kSlabVoxels ||
                               (budget.limitBytes != 0 && solidVoxels * 48 + structureBytes > budget.limitBytes);
            const std::string what =
                detail::concat(path, ": filling the solid at ", grid.extent.dim(0), "x", grid.extent.dim(1), "x",
                               grid.extent.dim(2), " (", solidVoxels, " voxels)");
            const Stopwatch fillClock;
            if (boxed && octreeLike) {
                constexpr int kSolidChunkLevel = 7;
                const uint64_t perThread = (uint64_t(1) << (3 * kSolidChunkLevel)) * 40;
                budget.require(perThread * threads + structureBytes + windingBytes, what);
                volume = OctreeVolume::buildByChunks(
                    grid.extent, grid.xform, kSolidChunkLevel,
                    [&runs](const CoordBBox& box, VoxelRecords& out) { runs.voxelsIn(box, out); },
                    [&runs](const CoordBBox& box, Rgba8& colour) {
                        uint32_t packed = 0;
                        if (!runs.uniformIn(box, packed)) return false;
                        colour = Rgba8(packed);
                        return true;
                    });
                stages.add("streamed",
                           detail::concat("solid runs into octree chunks of up to ", int64_t(1) << kSolidChunkLevel,
                                          "^3, one per thread, each built into its subtree"));
                if (storageName == DagVolume::kName) volume = convertVolume(*volume, storageBackend(target));
            } else if (boxed) {
                budget.require(kSlabVoxels * 48 + structureBytes + windingBytes, what);
                volume = storageBackend(target).create(grid.extent, grid.xform);
                // Slabs of whole x rows holding about kSlabVoxels voxels each.
                const int64_t rowVoxels = std::max<int64_t>(1, grid.extent.dim(1) * grid.extent.dim(2));
                const int32_t slab = int32_t(std::max<int64_t>(1, int64_t(kSlabVoxels) / rowVoxels));
                for (int64_t x = grid.extent.min.x; x <= grid.extent.max.x; x += slab) {
                    CoordBBox box = grid.extent;
                    box.min.x = int32_t(x);
                    box.max.x = int32_t(std::min<int64_t>(grid.extent.max.x, x + slab - 1));
                    VoxelRecords part;
                    runs.voxelsIn(box, part);
                    volume->insertBatch(part.data(), part.size());
                }
                stages.add("streamed", "solid runs into slabs along x, each inserted before the next");
            } else {
                budget.require(solidVoxels * 48 + structureBytes + windingBytes, what);
                voxels = runs.voxels(o.threads);
            }
            vs.voxels = solidVoxels;
            vs.milliseconds += fillClock.milliseconds();
            const bool winding = report.method == SolidMethod::Winding;
            stages.add("solid_method", winding ? "winding" : "exact");
            stages.add("solid_reason", report.reason);
            if (winding) {
                const std::string repair = report.repair.summary();
                if (!repair.empty())
                    std::fprintf(stderr, "vdbvox: %s: orientation repair: %s\n", path.c_str(), repair.c_str());
                stages.add("orientation_repair", repair.empty() ? "none needed" : repair);
                stages.add("duplicate_triangles_dropped", report.repair.duplicateTriangles);
                stages.add("patches", report.repair.patches);
                stages.add("patches_turned", report.repair.flippedPatches);
                stages.add("winding_evaluations", report.evaluations);
                stages.add("winding_close_evaluations", report.closeEvaluations);
                stages.add("winding_undecided_evaluations", report.undecidedEvaluations);
                stages.add("feature_edges", report.featureEdges);
                stages.add("predicted_columns", report.predictedColumns);
                stages.add("mispredicted_columns", report.mispredictedColumns);
                stages.add("stretches", report.stretches);
                stages.add("stretches_voxel_by_voxel", report.stretchesVoxelByVoxel);
                stages.add("evaluations_per_solid_voxel",
                           solidVoxels == 0 ? 0.0 : double(report.evaluations) / double(solidVoxels));
            }
        } else if (chunked) {
            // The octree builds chunk by chunk: cubes of 1024^3 (the whole
            // tree when it is smaller: buildByChunks clamps the level, and the
            // bins then hold one cube), each voxelized from the triangles
            // binned to it and built into its own subtree.
            const Stopwatch chunkClock;
            const int chunkLevel = 10;
            const SurfaceChunks chunks(mesh, grid, int64_t(1) << chunkLevel);
            const SurfaceMode mode = o.thin ? SurfaceMode::Thin : SurfaceMode::Conservative;
            // (The producer runs on several threads at once: one cube each.
            // A cube's normals are its voxels' own, so they gather in any
            // order; the field is built from all of them at the end.)
            std::atomic<uint64_t> tests{0}, produced{0};
            std::mutex normalsMutex;
            volume = OctreeVolume::buildByChunks(
                grid.extent, grid.xform, chunkLevel, [&](const CoordBBox& box, VoxelRecords& out) {
                    VoxelizeStats s;
                    std::vector<NormalRecord> cubeNormals;
                    out = chunks.voxelize(box, o.threads, mode, &s, o.storeNormals ? &cubeNormals : nullptr);
                    produced += out.size();
                    tests += s.candidateTests;
                    if (!cubeNormals.empty()) {
                        const std::lock_guard<std::mutex> lock(normalsMutex);
                        normals.insert(normals.end(), cubeNormals.begin(), cubeNormals.end());
                    }
                });
            vs.voxels = produced.load();
            vs.triangles = mesh.triangles.size();
            vs.zeroAreaTriangles = chunks.zeroAreaTriangles();
            vs.candidateTests = tests.load();
            vs.milliseconds = chunkClock.milliseconds();
            stages.add("streamed", detail::concat("octree chunks of up to ", int64_t(1) << chunkLevel,
                                                  "^3, one per thread, each built into its subtree and laid out in "
                                                  "Morton order (voxelize_ms includes the build)"));
            if (storageName == DagVolume::kName) volume = convertVolume(*volume, storageBackend(target));
        } else if (streamed) {
            volume = storageBackend(target).create(grid.extent, grid.xform);
            voxelizeSurfaceInto(*volume, mesh, grid, &vs, o.threads,
                                o.thin ? SurfaceMode::Thin : SurfaceMode::Conservative,
                                o.storeNormals ? &normals : nullptr, kSlabVoxels);
            stages.add("streamed", "slabs along x, each inserted before the next (voxelize_ms includes the inserts)");
        } else {
            voxels = voxelizeSurface(mesh, grid, &vs, o.threads, o.thin ? SurfaceMode::Thin : SurfaceMode::Conservative,
                                     o.storeNormals ? &normals : nullptr);
        }
        voxelCount = streamed || volume ? vs.voxels : voxels.size();
        if (o.storeNormals && solid && !mesh.isPointCloud()) {
            // The solid's surface voxels take the normals of the triangles
            // that cross them; its interior gets none (and still merges).
            VoxelizeStats surfaceStats;
            voxelizeSurface(mesh, grid, &surfaceStats, o.threads, SurfaceMode::Conservative, &normals);
        }
    } catch (const Interrupted&) {
        throw;
    } catch (const Error& e) {
        throw Error(path + ": " + e.what());
    }
    if (vs.zeroAreaTriangles > 0)
        std::fprintf(stderr,
                     "vdbvox: warning: %s: %llu of %llu triangles have no area at a voxel of %g (slivers, or "
                     "points on one line) and were left out\n",
                     path.c_str(), static_cast<unsigned long long>(vs.zeroAreaTriangles),
                     static_cast<unsigned long long>(vs.triangles), grid.xform.voxelSize());
    if (voxelCount == 0 && solid)
        throw Error(path + detail::concat(": the solid at ", grid.extent.dim(0), "x", grid.extent.dim(1), "x",
                                          grid.extent.dim(2),
                                          " is empty: the surface encloses no voxel centre (a sheet, or thinner than "
                                          "a voxel); the surface voxelization keeps it; nothing was written"));
    if (voxelCount == 0)
        throw Error(path + detail::concat(": voxelizing at ", grid.extent.dim(0), "x", grid.extent.dim(1), "x",
                                          grid.extent.dim(2), " gave no voxels (",
                                          vs.zeroAreaTriangles == vs.triangles
                                              ? "every triangle has no area at this voxel size"
                                              : "no triangle reaches a voxel",
                                          "); nothing was written"));
    stages.add("voxelize_ms", vs.milliseconds);
    stages.add("triangles", vs.triangles);
    stages.add("skipped_degenerate_triangles", mesh.skippedTriangles + vs.zeroAreaTriangles);
    stages.add("candidate_tests", vs.candidateTests);
    sw.restart();
    if (!volume) {
        volume = storageBackend(target).create(grid.extent, grid.xform);
        volume->insertBatch(voxels.data(), voxels.size());
        VoxelRecords().swap(voxels);
    }
    if (o.storeNormals) {
        if (mesh.isPointCloud())
            std::fprintf(stderr,
                         "vdbvox: warning: %s: --store-normals keeps triangles' normals; a point cloud's "
                         "are not stored yet\n",
                         path.c_str());
        std::shared_ptr<const NormalField> field = NormalField::build(std::move(normals));
        // Normals of conservative surface voxels the solid does not hold are never shaded: dropped.
        if (solid) field = field->filtered([&](const Coord& c) { return !volume->getVoxel(c).isEmpty(); });
        volume->setNormals(std::move(field));
        stages.add("stored_normals", volume->normals() ? volume->normals()->count() : uint64_t(0));
    }
    volume->activeVoxelCount(); // completes deferred builds inside the timing
    stages.add("build_ms", sw.milliseconds());
    return volume;
}

} // namespace vdbvox::cli
