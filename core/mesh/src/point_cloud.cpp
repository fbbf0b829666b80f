// point_cloud.cpp — occupied voxels, per-point areas (a hash grid for the
// nearest neighbours) and the winding-number solid of oriented clouds (host, TBB).
#include "vdbvox/mesh/point_cloud.h"

#include "winding_fill.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/winding_number.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <unordered_map>

namespace vdbvox {

namespace {

struct Occupied {
    Coord coord;
    uint32_t r = 0, g = 0, b = 0, a = 0, n = 0; ///< colour sums and the point count
};

/// The occupied voxels, sorted, with mean colours.
std::vector<Occupied> occupiedVoxels(const Mesh& cloud, const GridPlacement& placement, tbb::task_arena& arena)
{
    std::vector<std::pair<Coord, uint32_t>> keyed(cloud.positions.size());
    const CoordBBox& ext = placement.extent;
    arena.execute([&] {
        tbb::parallel_for(size_t(0), cloud.positions.size(), [&](size_t i) {
            const DVec3 q = placement.xform.worldToIndex(cloud.positions[i]);
            Coord c(int32_t(std::floor(q.x)), int32_t(std::floor(q.y)), int32_t(std::floor(q.z)));
            c = Coord(std::clamp(c.x, ext.min.x, ext.max.x), std::clamp(c.y, ext.min.y, ext.max.y),
                      std::clamp(c.z, ext.min.z, ext.max.z));
            keyed[i] = {c, uint32_t(i)};
        });
        tbb::parallel_sort(keyed.begin(), keyed.end(), [](const auto& p, const auto& q) {
            return p.first != q.first ? p.first < q.first : p.second < q.second;
        });
    });
    std::vector<Occupied> out;
    for (const auto& [c, i] : keyed) {
        if (out.empty() || out.back().coord != c) out.push_back({c});
        const Rgba8 col = i < cloud.vertexColours.size() ? cloud.vertexColours[i] : kDefaultMeshColour;
        Occupied& o = out.back();
        o.r += col.r();
        o.g += col.g();
        o.b += col.b();
        o.a += col.a();
        ++o.n;
    }
    return out;
}

Rgba8 meanColour(const Occupied& o)
{
    auto mean = [&](uint32_t s) { return uint8_t((s + o.n / 2) / o.n); };
    Rgba8 c(mean(o.r), mean(o.g), mean(o.b), mean(o.a));
    return c.isEmpty() ? Rgba8(c.r(), c.g(), c.b(), 1) : c;
}

} // namespace

VoxelRecords voxelizePoints(const Mesh& cloud, const GridPlacement& placement, VoxelizeStats* stats, int threads)
{
    const Stopwatch sw;
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    const std::vector<Occupied> occupied = occupiedVoxels(cloud, placement, arena);
    VoxelRecords out;
    out.reserve(occupied.size());
    for (const Occupied& o : occupied) out.push_back({o.coord, meanColour(o)});
    if (stats) {
        stats->triangles = 0;
        stats->voxels = out.size();
        stats->candidateTests = cloud.positions.size();
        stats->milliseconds = sw.milliseconds();
    }
    return out;
}

std::vector<double> pointAreas(const std::vector<DVec3>& points, int k, int threads)
{
    const size_t n = points.size();
    VDBVOX_CHECK(n > size_t(k), "a point cloud needs more than ", k, " points to estimate the area each stands for");
    DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const DVec3& p : points) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    // Cells of about the spacing of a surface sampled by n points.
    const double diag = glm::length(hi - lo);
    VDBVOX_CHECK(diag > 0.0, "every point of the cloud is at one position");
    const double cell = std::max(diag / std::sqrt(double(n)), diag * 1e-6);
    auto key = [&](int64_t x, int64_t y, int64_t z) {
        return uint64_t(x & 0x1fffff) | (uint64_t(y & 0x1fffff) << 21) | (uint64_t(z & 0x1fffff) << 42);
    };
    auto cellOf = [&](const DVec3& p, int64_t& x, int64_t& y, int64_t& z) {
        x = int64_t(std::floor((p.x - lo.x) / cell));
        y = int64_t(std::floor((p.y - lo.y) / cell));
        z = int64_t(std::floor((p.z - lo.z) / cell));
    };
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    grid.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        int64_t x, y, z;
        cellOf(points[i], x, y, z);
        grid[key(x, y, z)].push_back(uint32_t(i));
    }
    std::vector<double> areas(n);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), n, [&](size_t i) {
            int64_t cx, cy, cz;
            cellOf(points[i], cx, cy, cz);
            std::vector<double> best; // the k smallest squared distances, a max-heap
            for (int64_t ring = 0;; ++ring) {
                // Every point within ring * cell has been seen once the ring is done.
                for (int64_t dx = -ring; dx <= ring; ++dx)
                    for (int64_t dy = -ring; dy <= ring; ++dy)
                        for (int64_t dz = -ring; dz <= ring; ++dz) {
                            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
                            const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
                            if (it == grid.end()) continue;
                            for (uint32_t j : it->second) {
                                if (j == i) continue;
                                const DVec3 d = points[j] - points[i];
                                const double d2 = glm::dot(d, d);
                                if (best.size() < size_t(k)) {
                                    best.push_back(d2);
                                    std::push_heap(best.begin(), best.end());
                                } else if (d2 < best.front()) {
                                    std::pop_heap(best.begin(), best.end());
                                    best.back() = d2;
                                    std::push_heap(best.begin(), best.end());
                                }
                            }
                        }
                const double reach = double(ring) * cell;
                if (best.size() == size_t(k) && best.front() <= reach * reach) break;
                if (ring > 4096) break; // far outliers: take what was found
            }
            const double rk2 = best.empty() ? 0.0 : best.front();
            areas[i] = 3.14159265358979323846 * rk2 / double(k);
        });
    });
    return areas;
}

VoxelRecords voxelizePointsSolid(const Mesh& cloud, const GridPlacement& placement, VoxelizeStats* stats, int threads,
                                 SolidReport* report)
{
    const Stopwatch sw;
    const size_t n = cloud.positions.size();
    VDBVOX_CHECK(n >= 4, "a point cloud of ", n, n == 1 ? " point" : " points",
                 " bounds no volume; --solid needs a sampled surface");
    VDBVOX_CHECK(cloud.normals.size() == n,
                 "the point cloud has no normals, so it has no inside to fill: --solid needs oriented points "
                 "(PLY nx ny nz, or .xyz lines of 6 values); the surface voxelization works without them");
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    std::vector<DVec3> index(n), normals(n);
    for (size_t i = 0; i < n; ++i) {
        index[i] = placement.xform.worldToIndex(cloud.positions[i]);
        const DVec3 nv(cloud.normals[i]);
        const double len = glm::length(nv);
        VDBVOX_CHECK(len > 0.0 && std::isfinite(len), "point ", i,
                     " has a zero-length normal; --solid needs every point oriented");
        normals[i] = nv / len;
    }
    const std::vector<double> areas = pointAreas(index, 8, threads);
    const WindingNumber tree = WindingNumber::fromPoints(index, normals, areas);
    const std::vector<Occupied> occupied = occupiedVoxels(cloud, placement, arena);
    DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const DVec3& p : index) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    auto boundaries = [&](int32_t x, int32_t y, std::vector<StretchBoundary>& out) {
        auto it = std::lower_bound(occupied.begin(), occupied.end(), Coord(x, y, std::numeric_limits<int32_t>::min()),
                                   [](const Occupied& o, const Coord& c) { return o.coord < c; });
        for (; it != occupied.end() && it->coord.x == x && it->coord.y == y; ++it)
            out.push_back({it->coord.z, meanColour(*it).packed(), true, 0});
    };
    auto never = [](int32_t, int32_t) { return false; }; // no crossings to predict with
    WindingFillResult fill = fillByWinding(tree, Transform(), placement.extent, lo, hi, boundaries, never, arena);
    if (report) {
        report->method = SolidMethod::Winding;
        report->reason = "a point cloud: inside by winding number of its oriented points";
        fill.counters.reportTo(*report);
    }
    if (stats) {
        stats->triangles = 0;
        stats->voxels = fill.runs.voxelCount();
        stats->candidateTests = n;
        stats->milliseconds = sw.milliseconds();
    }
    return fill.runs.voxels(threads);
}

} // namespace vdbvox
