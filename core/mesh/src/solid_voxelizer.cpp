// solid_voxelizer.cpp — interior fill of closed meshes by exact column
// parity (host).  The only file of the mesh concern that includes CGAL.
#include "vdbvox/mesh/solid_voxelizer.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/closed_mesh.h"

#include "column_crossings.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace vdbvox {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = Kernel::Point_2;

namespace {

/// Top-left rule for a counter-clockwise projected triangle: a point on edge
/// a->b belongs to the triangle when the edge is a "top" edge (horizontal,
/// going left) or a "left" edge (going down).
bool topLeft(const Point2& a, const Point2& b)
{
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    return (dy == 0.0 && dx < 0.0) || dy < 0.0;
}

} // namespace

std::vector<ColumnCrossing> columnCrossings(const Mesh& mesh, const GridPlacement& placement, tbb::task_arena& arena)
{
    const Transform& xform = placement.xform;
    const CoordBBox& ext = placement.extent;
    const int64_t nx = ext.dim(0), ny = ext.dim(1);

    constexpr size_t kChunk = 2048;
    const size_t nTri = mesh.triangles.size(), chunks = (nTri + kChunk - 1) / kChunk;
    std::vector<std::vector<ColumnCrossing>> chunkCrossings(chunks);
    Progress progress("voxelizing (solid)", chunks);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), chunks, [&](size_t ci) {
            progress.advance();
            auto& out = chunkCrossings[ci];
            for (size_t t = ci * kChunk; t < std::min(nTri, (ci + 1) * kChunk); ++t) {
                const auto& tri = mesh.triangles[t];
                DVec3 p[3];
                for (int k = 0; k < 3; ++k) p[k] = xform.worldToIndex(mesh.positions[tri[size_t(k)]]);
                Point2 a(p[0].x, p[0].y), b(p[1].x, p[1].y), c(p[2].x, p[2].y);
                const CGAL::Orientation o = CGAL::orientation(a, b, c);
                if (o == CGAL::COLLINEAR) continue;                       // vertical: crossed by no column line
                const int8_t jump = o == CGAL::COUNTERCLOCKWISE ? -1 : 1; // counter-clockwise from above: faces up
                if (o == CGAL::CLOCKWISE) {
                    std::swap(b, c);
                    std::swap(p[1], p[2]);
                }
                const int32_t x0 = std::max<int32_t>(0, int32_t(std::floor(std::min({a.x(), b.x(), c.x()}) - 0.5)));
                const int32_t x1 =
                    std::min<int32_t>(int32_t(nx - 1), int32_t(std::ceil(std::max({a.x(), b.x(), c.x()}) - 0.5)));
                const int32_t y0 = std::max<int32_t>(0, int32_t(std::floor(std::min({a.y(), b.y(), c.y()}) - 0.5)));
                const int32_t y1 =
                    std::min<int32_t>(int32_t(ny - 1), int32_t(std::ceil(std::max({a.y(), b.y(), c.y()}) - 0.5)));
                const int32_t material =
                    t < mesh.triangleMaterial.size() ? mesh.triangleMaterial[t] : -1; // may be empty
                const uint32_t colour =
                    material >= 0 ? mesh.materials[size_t(material)].diffuse.packed() : kDefaultMeshColour.packed();
                const Point2* e[3][2] = {{&a, &b}, {&b, &c}, {&c, &a}};
                const DVec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
                for (int32_t x = x0; x <= x1; ++x)
                    for (int32_t y = y0; y <= y1; ++y) {
                        const Point2 q(x + 0.5, y + 0.5);
                        bool inside = true;
                        for (int k = 0; k < 3 && inside; ++k) {
                            const CGAL::Orientation s = CGAL::orientation(*e[k][0], *e[k][1], q);
                            inside = s == CGAL::LEFT_TURN || (s == CGAL::COLLINEAR && topLeft(*e[k][0], *e[k][1]));
                        }
                        if (!inside) continue;
                        // Height of the triangle's plane above (x+0.5, y+0.5).
                        const double z = p[0].z - (n.x * (q.x() - p[0].x) + n.y * (q.y() - p[0].y)) / n.z;
                        out.push_back({uint64_t(x) * uint64_t(ny) + uint64_t(y), z, colour, jump});
                    }
            }
        });
    });
    progress.finish();
    std::vector<ColumnCrossing> all;
    for (auto& c : chunkCrossings) {
        all.insert(all.end(), c.begin(), c.end());
        std::vector<ColumnCrossing>().swap(c);
    }
    arena.execute([&] {
        tbb::parallel_sort(all.begin(), all.end(), [](const ColumnCrossing& p, const ColumnCrossing& q) {
            return p.column != q.column ? p.column < q.column : (p.z != q.z ? p.z < q.z : p.colour < q.colour);
        });
    });
    return all;
}

namespace {

/// The exact path: parity of the column crossings, as runs.
SolidRuns voxelizeSolidByParity(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats, int threads)
{
    const Stopwatch sw;
    const CoordBBox& ext = placement.extent;
    const int64_t nx = ext.dim(0), ny = ext.dim(1), nz = ext.dim(2);
    const size_t nTri = mesh.triangles.size();
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    const std::vector<ColumnCrossing> all = columnCrossings(mesh, placement, arena);
    // Pairs (entry, exit) per column: centres strictly between them are
    // inside.  An odd count can only come from a grid that cuts the mesh: the
    // last crossing then has no partner and is ignored.  Columns come in
    // (x, y) order, so each row's runs are one stretch of `all`.
    auto spanOf = [&](size_t k, int32_t& z0, int32_t& z1) {
        z0 = std::max<int32_t>(0, int32_t(std::ceil(all[k].z - 0.5)));
        z1 = std::min<int32_t>(int32_t(nz - 1), int32_t(std::ceil(all[k + 1].z - 0.5)) - 1);
    };
    std::vector<size_t> rowFirst(size_t(nx) + 1, all.size());
    for (size_t i = all.size(); i-- > 0;) rowFirst[size_t(all[i].column / uint64_t(ny))] = i;
    for (size_t x = size_t(nx); x-- > 0;) rowFirst[x] = std::min(rowFirst[x], rowFirst[x + 1]);
    std::vector<std::vector<SolidRun>> rows(static_cast<size_t>(nx));
    arena.execute([&] {
        tbb::parallel_for(size_t(0), size_t(nx), [&](size_t x) {
            std::vector<SolidRun>& out = rows[x];
            for (size_t i = rowFirst[x]; i < rowFirst[x + 1];) {
                size_t j = i;
                while (j < rowFirst[x + 1] && all[j].column == all[i].column) ++j;
                const int32_t y = int32_t(all[i].column % uint64_t(ny));
                for (size_t k = i; k + 1 < j; k += 2) {
                    int32_t z0, z1;
                    spanOf(k, z0, z1);
                    if (z0 <= z1) out.push_back({y, z0, z1, all[k].colour});
                }
                i = j;
            }
        });
    });
    SolidRuns runs(0, std::move(rows));
    if (stats) {
        stats->triangles = nTri;
        stats->voxels = runs.voxelCount();
        stats->candidateTests = all.size();
        stats->milliseconds = sw.milliseconds();
    }
    return runs;
}

} // namespace

SolidRuns voxelizeSolidRuns(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats, int threads,
                            SolidMethod method, SolidReport* report)
{
    const ClosedMeshCheck closed = checkClosedMesh(mesh);
    const std::string problem = closed.problem();
    SolidReport rep;
    if (method == SolidMethod::Exact)
        VDBVOX_CHECK(problem.empty(), "the mesh does not bound a volume (", closed.problemWithExamples(),
                     "), so --solid=exact has no inside to fill; --solid (or --solid=winding) decides the inside by "
                     "winding number instead");
    SolidRuns runs;
    if (method != SolidMethod::Winding && problem.empty()) {
        rep.method = SolidMethod::Exact;
        rep.reason = "closed and consistently oriented: inside by exact parity";
        runs = voxelizeSolidByParity(mesh, placement, stats, threads);
    } else {
        rep.method = SolidMethod::Winding;
        rep.reason = problem.empty() ? std::string("--solid=winding: inside by winding number")
                                     : problem + ": inside by winding number";
        runs = voxelizeSolidByWinding(mesh, placement, stats, threads, rep);
    }
    if (report) *report = rep;
    return runs;
}

VoxelRecords voxelizeSolid(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats, int threads,
                           SolidMethod method, SolidReport* report)
{
    const Stopwatch sw;
    const SolidRuns runs = voxelizeSolidRuns(mesh, placement, stats, threads, method, report);
    VoxelRecords voxels = runs.voxels(threads);
    if (stats) stats->milliseconds = sw.milliseconds(); // the fill and its expansion
    return voxels;
}

} // namespace vdbvox
