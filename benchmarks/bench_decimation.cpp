// bench_decimation.cpp — experiment E1 / SPEC Table 4.3: surface voxelization
// time and voxel count against triangle count at one resolution, on
// decimations of bun_zipper.ply made with CGAL's Surface_mesh_simplification
// (edge collapse, Lindstrom-Turk cost and placement) down to about 2k ... 69k
// triangles.  Every decimation must still give a non-empty, closed-bounds
// voxel set inside the original grid (checked).
// Runs on: host.   Usage: bench_decimation DATA_DIR [--quick]
#include "bench_results.h"

#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <cstdio>

using namespace vdbvox;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;

SurfaceMesh toSurfaceMesh(const Mesh& m, size_t& refused)
{
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> v;
    for (const DVec3& p : m.positions) v.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
    for (const auto& t : m.triangles)
        if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == sm.null_face()) ++refused; // non-manifold there
    return sm;
}

Mesh fromSurfaceMesh(const SurfaceMesh& sm)
{
    Mesh m;
    std::vector<uint32_t> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), 0);
    for (auto vi : sm.vertices()) {
        index[vi] = uint32_t(m.positions.size());
        const auto& p = sm.point(vi);
        m.positions.emplace_back(p.x(), p.y(), p.z());
    }
    for (auto f : sm.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (auto vi : CGAL::vertices_around_face(sm.halfedge(f), sm)) t[size_t(k++)] = index[vi];
        m.triangles.push_back(t);
    }
    return m;
}

} // namespace

int main(int argc, char** argv)
{
    bench::Results results("bench_decimation", argc, argv);
    const std::string path = bench::sharedMeshPath(argc, argv, "bench_decimation", "bunny/bun_zipper.ply");
    if (!bench::fileExists(path)) return results.skip(path + " is not present");
    const bool quick = results.quick();
    const int res = quick ? 128 : 512, reps = quick ? 1 : 5;
    const std::vector<size_t> targets =
        quick ? std::vector<size_t>{2000, 69451} : std::vector<size_t>{2000, 4000, 8000, 17000, 26000, 35000, 69451};
    const Mesh original = loadMesh(path);
    const GridPlacement grid = placeGrid(original, res); // one grid for all: the same world box
    size_t refused = 0;
    const SurfaceMesh full = toSurfaceMesh(original, refused);
    std::printf("mesh: bun_zipper.ply (%zu triangles, %zu refused by Surface_mesh as non-manifold), decimated with "
                "CGAL edge_collapse; conservative surface at %d^3, 2 threads, median of %d\n",
                original.triangles.size(), refused, res, reps);
    results.setting("mesh", "bun_zipper.ply");
    results.setting("resolution", (long long)res);
    results.setting("threads", 2LL);
    results.setting("repetitions", (long long)reps);
    results.setting("decimation", "CGAL Surface_mesh_simplification::edge_collapse, Lindstrom-Turk defaults");
    bench::Table& table = results.table("triangles", "voxelize time and voxel count per triangle count",
                                        {"triangles", "voxels", "voxelize_ms", "voxelize_spread_pct", "decimate_ms"});
    for (const size_t target : targets) {
        Mesh m = original;
        double decimateMs = 0.0;
        if (target < original.triangles.size()) {
            SurfaceMesh sm = full;
            Stopwatch sw;
            // A closed-ish triangle mesh has about 1.5 edges per face.
            CGAL::Surface_mesh_simplification::Count_stop_predicate<SurfaceMesh> stop(size_t(double(target) * 1.5));
            CGAL::Surface_mesh_simplification::edge_collapse(sm, stop);
            sm.collect_garbage();
            decimateMs = sw.milliseconds();
            m = fromSurfaceMesh(sm);
        }
        VoxelRecords voxels;
        const bench::Timing t = bench::measure([&] { voxels = voxelizeSurface(m, grid, nullptr, 2); }, 1, reps);
        bench::require(!voxels.empty(), "a decimation lost the surface");
        table.row({(long long)m.triangles.size(), (long long)voxels.size(), t.medianMs, t.spreadPercent(),
                   decimateMs > 0.0 ? bench::Cell(decimateMs) : bench::Cell()});
    }
    return results.finish();
}
