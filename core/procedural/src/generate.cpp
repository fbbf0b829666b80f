// generate.cpp — shapes and scenes voxelized into a backend, x-slabs in parallel (host).
#include "vdbvox/procedural/generate.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/memory_budget.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/system.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/volume/volume.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/scene_node.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace vdbvox {

namespace {

/// The index box of `extent` that can contain voxels inside a world box.
CoordBBox candidateBox(const DVec3& lo, const DVec3& hi, const Transform& xform, const CoordBBox& extent)
{
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return CoordBBox();
    const DVec3 ilo = xform.worldToIndex(lo), ihi = xform.worldToIndex(hi);
    CoordBBox box;
    for (int a = 0; a < 3; ++a) {
        // A voxel is inside when its centre (i + 0.5) is; widen by one for rounding.
        const double l = std::floor(ilo[a] - 0.5) - 1.0, h = std::ceil(ihi[a] - 0.5) + 1.0;
        const double cl = std::max(l, double(extent.min[a])), ch = std::min(h, double(extent.max[a]));
        if (!(cl <= ch)) return CoordBBox();
        (a == 0 ? box.min.x : a == 1 ? box.min.y : box.min.z) = int32_t(cl);
        (a == 0 ? box.max.x : a == 1 ? box.max.y : box.max.z) = int32_t(ch);
    }
    return box;
}

CoordBBox candidateBox(const SceneNode& scene, const Transform& xform, const CoordBBox& extent)
{
    DVec3 lo, hi;
    scene.worldBounds(lo, hi);
    return candidateBox(lo, hi, xform, extent);
}

/// A leaf over a borrowed shape (the single-shape generateInto overload).
class BorrowedShape final : public SceneNode {
public:
    BorrowedShape(const Shape& s, Rgba8 c) : mShape(s), mColour(c) {}
    double signedDistance(const DVec3& p) const override { return mShape.signedDistance(p); }
    Rgba8 colourAt(const DVec3&) const override { return mColour; }
    void worldBounds(DVec3& lo, DVec3& hi) const override { mShape.worldBounds(lo, hi); }
    bool boundsDistance() const override { return mShape.boundsDistance(); }

private:
    const Shape& mShape;
    Rgba8 mColour;
};

constexpr uint64_t kSlabVoxelBytes = sizeof(VoxelRecord);
constexpr uint64_t kChunkStagingBytes = uint64_t(512) << 20;

/// Slabs evaluated at once: enough to keep every worker busy, fewer when the
/// slabs are large, so the staging stays near kChunkStagingBytes.
int32_t slabsPerChunk(const CoordBBox& box, int threads)
{
    const int workers = threads > 0 ? threads : hardwareThreads();
    const uint64_t slabBytes = std::max<uint64_t>(1, uint64_t(box.dim(1)) * uint64_t(box.dim(2)) * kSlabVoxelBytes);
    const uint64_t fit = kChunkStagingBytes / slabBytes;
    return int32_t(std::clamp<uint64_t>(fit, uint64_t(workers), uint64_t(std::max(8, 4 * workers))));
}

} // namespace

uint64_t generateStagingBytes(const SceneNode& scene, const Transform& xform, const CoordBBox& extent, int threads)
{
    const CoordBBox box = candidateBox(scene, xform, extent);
    if (box.empty()) return 0;
    return uint64_t(slabsPerChunk(box, threads)) * uint64_t(box.dim(1)) * uint64_t(box.dim(2)) * kSlabVoxelBytes;
}

uint64_t estimateSceneVoxels(const SceneNode& scene, const Transform& xform, const CoordBBox& extent)
{
    return uint64_t(candidateBox(scene, xform, extent).volume());
}

uint64_t estimateShapeVoxels(const Shape& shape, const Transform& xform, int res)
{
    return estimateSceneVoxels(BorrowedShape(shape, Rgba8()), xform, CoordBBox::fromDim(res, res, res));
}

GenerateStats generateInto(Volume& volume, const SceneNode& scene, int threads, bool erase, const MemoryBudget* budget)
{
    const auto start = std::chrono::steady_clock::now();
    GenerateStats stats;
    const CoordBBox box = candidateBox(scene, volume.transform(), volume.extent());
    if (box.empty()) return stats;
    const Transform xform = volume.transform();

    // Slabs of constant x, evaluated in parallel a chunk at a time and
    // inserted in x order: the batches arrive sorted, the result does not depend
    // on scheduling, and the staging memory stays bounded by one chunk.
    const int32_t chunk = slabsPerChunk(box, threads);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    std::vector<std::vector<VoxelRecord>> slabs(static_cast<size_t>(chunk));
    std::vector<uint64_t> evaluated(static_cast<size_t>(chunk));
    // With a distance bound a voxel centre outside by d vouches for the
    // centres within d along its row: the walk along z steps past them
    // unevaluated (less a part in 10^9 for rounding), as a sphere tracer does.
    const bool bounded = scene.boundsDistance();
    const double voxel = xform.voxelSize();
    Progress progress("generating", uint64_t(box.dim(0)));
    for (int32_t x0 = box.min.x; x0 <= box.max.x; x0 += chunk) {
        const int32_t x1 = int32_t(std::min<int64_t>(int64_t(x0) + chunk - 1, box.max.x));
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int32_t>(x0, x1 + 1), [&](const tbb::blocked_range<int32_t>& r) {
                for (int32_t x = r.begin(); x != r.end(); ++x) {
                    auto& slab = slabs[size_t(x - x0)];
                    slab.clear();
                    uint64_t count = 0;
                    for (int32_t y = box.min.y; y <= box.max.y; ++y) {
                        // Ctrl-C is honoured within a row, not only between
                        // chunks (a chunk of an expensive shape takes seconds).
                        throwIfInterrupted("generating");
                        for (int64_t z = box.min.z; z <= box.max.z;) {
                            const Coord c(x, y, int32_t(z));
                            const DVec3 p = xform.voxelCenter(c);
                            const double d = scene.signedDistance(p);
                            ++count;
                            if (d <= 0.0) {
                                slab.push_back({c, erase ? Rgba8() : scene.colourAt(p).normalized()});
                                ++z;
                                continue;
                            }
                            // Centres j voxels on lie j voxels away: outside while j < d
                            // (a NaN vouches for nothing).
                            const double clear = bounded && !std::isnan(d) ? std::floor(d / voxel * (1.0 - 1e-9)) : 0.0;
                            z += 1 + int64_t(std::min(clear, double(box.max.z - z)));
                        }
                    }
                    evaluated[size_t(x - x0)] = count;
                }
            });
        });
        for (int32_t x = x0; x <= x1; ++x) {
            const auto& slab = slabs[size_t(x - x0)];
            volume.insertBatch(slab.data(), slab.size());
            stats.voxelsSet += slab.size();
            stats.voxelsEvaluated += evaluated[size_t(x - x0)];
        }
        progress.advance(uint64_t(x1 - x0 + 1));
        if (budget && budget->limitBytes > 0 && volume.memoryBytes() > budget->limitBytes)
            throw MemoryLimitError(detail::concat(
                "the ", volume.backendName(), " volume holds ", formatBytes(volume.memoryBytes()), " after ",
                x1 - box.min.x + 1, " of ", box.dim(0), " slabs, more than the memory limit of ",
                formatBytes(budget->limitBytes), " (raise it with --max-memory, or lower the resolution)"));
        if (x1 == box.max.x) break; // x0 += chunk would overflow at INT32_MAX
    }
    progress.finish();
    stats.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

GenerateStats generateInto(Volume& volume, const Shape& shape, Rgba8 colour, int threads)
{
    // alpha 0 carves: the shape's voxels are erased
    return generateInto(volume, BorrowedShape(shape, colour.normalized()), threads, colour.isEmpty());
}

uint64_t storeSceneNormals(Volume& volume, const SceneNode& scene, int threads)
{
    const Transform& xform = volume.transform();
    const double h = 0.1 * xform.voxelSize();
    const double voxel = xform.voxelSize();
    std::vector<NormalRecord> normals;
    std::vector<Coord> batch;
    std::vector<NormalRecord> found;
    std::vector<uint8_t> has;
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    // In batches: a solid's voxels are many, its surface few.
    auto flush = [&] {
        found.assign(batch.size(), NormalRecord());
        has.assign(batch.size(), 0);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, batch.size(), 4096), [&](const auto& r) {
                for (size_t i = r.begin(); i != r.end(); ++i) {
                    const Coord& c = batch[i];
                    const DVec3 p = xform.voxelCenter(c);
                    // A surface voxel: some face neighbour's centre is outside.
                    bool surface = false;
                    for (int a = 0; a < 3 && !surface; ++a)
                        for (int s = -1; s <= 1 && !surface; s += 2) {
                            DVec3 q = p;
                            q[a] += s * voxel;
                            surface = scene.signedDistance(q) > 0.0;
                        }
                    if (!surface) continue;
                    DVec3 g;
                    for (int a = 0; a < 3; ++a) {
                        DVec3 lo = p, hi = p;
                        lo[a] -= h;
                        hi[a] += h;
                        g[a] = scene.signedDistance(hi) - scene.signedDistance(lo);
                    }
                    const double len = glm::length(g);
                    if (!(len > 0.0) || !std::isfinite(len)) continue;
                    found[i] = {c, encodeOctahedral(Vec3(g / len))};
                    has[i] = 1;
                }
            });
        });
        for (size_t i = 0; i < batch.size(); ++i)
            if (has[i]) normals.push_back(found[i]);
        batch.clear();
    };
    constexpr size_t kBatch = size_t(1) << 20;
    volume.forEachActive([&](const Coord& c, Rgba8) {
        batch.push_back(c);
        if (batch.size() == kBatch) flush();
    });
    flush();
    const uint64_t count = normals.size();
    volume.setNormals(NormalField::build(std::move(normals)));
    return count;
}

} // namespace vdbvox
