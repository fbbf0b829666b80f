// test_voxelizer_reference.cpp — the voxelizers against CGAL's exact answers
// on real meshes, and the thin mode's separation property.
//
// Runs on: host.  This file includes CGAL (slow to compile): keep other tests out.
#include "test_util.h"

#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/solid_voxelizer.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/intersections.h>

#include <cstdio>
#include <filesystem>
#include <queue>
#include <set>
#include <unordered_set>

using namespace vdbvox;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

uint64_t key(const Coord& c)
{
    return (uint64_t(uint32_t(c.x)) << 42) | (uint64_t(uint32_t(c.y)) << 21) | uint64_t(uint32_t(c.z));
}

/// Empty voxels reachable from the grid's corner through face neighbours
/// (six = true) or through face, edge and corner neighbours (six = false).
bool reachesFromCorner(const std::unordered_set<uint64_t>& wall, const CoordBBox& box, const Coord& target, bool six)
{
    std::unordered_set<uint64_t> seen;
    std::queue<Coord> todo;
    todo.push(box.min);
    seen.insert(key(box.min));
    while (!todo.empty()) {
        const Coord c = todo.front();
        todo.pop();
        if (c == target) return true;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const int manhattan = std::abs(dx) + std::abs(dy) + std::abs(dz);
                    if (manhattan == 0 || (six && manhattan != 1)) continue;
                    const Coord n = c + Coord(dx, dy, dz);
                    if (!box.contains(n) || wall.count(key(n)) || !seen.insert(key(n)).second) continue;
                    todo.push(n);
                }
    }
    return false;
}

} // namespace

// Every voxel the exact predicate says touches a triangle (closed boxes) is
// set: zero false negatives; extras (double-precision SAT against exact
// arithmetic on the same index-space coordinates) stay under 0.01%.
TEST(VoxelizerReference, ConservativeSurfaceMatchesCgalDoIntersectOnTheBunny)
{
    REQUIRE_SHARED(path, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh mesh = loadMesh(path);
    for (int res : {128, 256}) {
        const GridPlacement grid = placeGrid(mesh, res);
        std::unordered_set<uint64_t> ours;
        for (const VoxelRecord& r : voxelizeSurface(mesh, grid, nullptr, 2)) ours.insert(key(r.coord));
        std::unordered_set<uint64_t> exact;
        for (const auto& t : mesh.triangles) {
            const DVec3 a = grid.xform.worldToIndex(mesh.positions[t[0]]),
                        b = grid.xform.worldToIndex(mesh.positions[t[1]]),
                        c = grid.xform.worldToIndex(mesh.positions[t[2]]);
            const K::Triangle_3 tri(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z));
            if (tri.is_degenerate()) continue;
            const DVec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
            for (int x = std::max(0, int(std::floor(lo.x)) - 1); x <= std::min(int(grid.extent.max.x), int(hi.x)); ++x)
                for (int y = std::max(0, int(std::floor(lo.y)) - 1); y <= std::min(int(grid.extent.max.y), int(hi.y));
                     ++y)
                    for (int z = std::max(0, int(std::floor(lo.z)) - 1);
                         z <= std::min(int(grid.extent.max.z), int(hi.z)); ++z)
                        if (CGAL::do_intersect(tri, CGAL::Bbox_3(x, y, z, x + 1, y + 1, z + 1)))
                            exact.insert(key(Coord(x, y, z)));
        }
        size_t missing = 0, extra = 0;
        for (uint64_t k : exact) missing += ours.count(k) ? 0 : 1;
        for (uint64_t k : ours) extra += exact.count(k) ? 0 : 1;
        std::printf("[ info ] %d^3: %zu voxels touch (CGAL), %zu missing, %zu extra\n", res, exact.size(), missing,
                    extra);
        EXPECT_EQ(missing, 0u) << res << "^3: voxels CGAL says touch but we did not set";
        EXPECT_LE(double(extra), 1e-4 * double(exact.size())) << res << "^3: " << extra << " extra of " << exact.size();
        EXPECT_GT(exact.size(), size_t(res) * size_t(res)) << "a real surface";
    }
}

// Solid fill at 128^3 on a watertight mesh against CGAL's Side_of_triangle_mesh
// at every voxel centre of the grid: differences under 0.01%.
TEST(VoxelizerReference, SolidMatchesCgalSideOfTriangleMeshOnTheArmadillo)
{
    REQUIRE_SHARED(path, "meshes/stanford/armadillo/libigl_armadillo.obj");
    const Mesh mesh = loadMesh(path);
    ASSERT_TRUE(checkClosedMesh(mesh).problem().empty()) << checkClosedMesh(mesh).problem();
    const GridPlacement grid = placeGrid(mesh, 128);
    std::unordered_set<uint64_t> ours;
    for (const VoxelRecord& r : voxelizeSolid(mesh, grid, nullptr, 2)) ours.insert(key(r.coord));

    CGAL::Surface_mesh<K::Point_3> sm;
    std::vector<CGAL::Surface_mesh<K::Point_3>::Vertex_index> v;
    for (const DVec3& p : mesh.positions) v.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
    for (const auto& t : mesh.triangles) ASSERT_NE(sm.add_face(v[t[0]], v[t[1]], v[t[2]]), sm.null_face());
    const CGAL::Side_of_triangle_mesh<CGAL::Surface_mesh<K::Point_3>, K> side(sm);
    size_t differ = 0, inside = 0;
    const CoordBBox& e = grid.extent;
    for (int x = e.min.x; x <= e.max.x; ++x)
        for (int y = e.min.y; y <= e.max.y; ++y)
            for (int z = e.min.z; z <= e.max.z; ++z) {
                const DVec3 p = grid.xform.voxelCenter(Coord(x, y, z));
                const bool in = side(K::Point_3(p.x, p.y, p.z)) == CGAL::ON_BOUNDED_SIDE;
                inside += in ? 1 : 0;
                differ += in != (ours.count(key(Coord(x, y, z))) > 0) ? 1 : 0;
            }
    std::printf("[ info ] 128^3: %zu interior voxel centres (CGAL), %zu differ\n", inside, differ);
    EXPECT_GT(inside, 100000u);
    EXPECT_LE(double(differ), 1e-4 * double(inside)) << differ << " of " << inside << " interior voxels differ";
}

// The conservative surface of a closed sphere separates inside from outside
// even for paths through edges and corners (26-separating); the thin one for
// paths through faces (6-separating), is a subset, and is markedly thinner.
TEST(VoxelizerReference, ThinModeIsSixSeparatingAndThinner)
{
    const Mesh sphere = test::uvSphere(DVec3(0.0), 1.0, 48, 96);
    const GridPlacement grid = placeGrid(sphere, 48, 0.0, 2);
    std::unordered_set<uint64_t> thick, thin;
    for (const VoxelRecord& r : voxelizeSurface(sphere, grid, nullptr, 2)) thick.insert(key(r.coord));
    for (const VoxelRecord& r : voxelizeSurface(sphere, grid, nullptr, 2, SurfaceMode::Thin)) thin.insert(key(r.coord));
    for (uint64_t k : thin) ASSERT_TRUE(thick.count(k)) << "thin voxels are a subset of the conservative ones";
    std::printf("[ info ] sphere at 48^3: %zu conservative, %zu thin voxels\n", thick.size(), thin.size());
    EXPECT_LT(double(thin.size()), 0.8 * double(thick.size())) << thin.size() << " vs " << thick.size();
    const Coord centre((grid.extent.max.x + 1) / 2, (grid.extent.max.y + 1) / 2, (grid.extent.max.z + 1) / 2);
    EXPECT_FALSE(reachesFromCorner(thin, grid.extent, centre, true))
        << "a face-connected path leaks through the thin shell";
    EXPECT_FALSE(reachesFromCorner(thick, grid.extent, centre, false)) << "a path leaks through the conservative shell";
    EXPECT_TRUE(reachesFromCorner(thin, grid.extent, centre, false))
        << "the thin shell is not 26-separating (it is thin)";

    // An axis-aligned plane: exactly one voxel thick in thin mode.
    Mesh quad;
    quad.positions = {DVec3(0.1, 0.1, 5.3), DVec3(9.9, 0.1, 5.3), DVec3(9.9, 9.9, 5.3), DVec3(0.1, 9.9, 5.3)};
    quad.triangles = {{0, 1, 2}, {0, 2, 3}};
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(10, 10, 10);
    std::set<int> layers;
    for (const VoxelRecord& r : voxelizeSurface(quad, g, nullptr, 1, SurfaceMode::Thin)) layers.insert(r.coord.z);
    EXPECT_EQ(layers, std::set<int>{5});
}

// Neighbouring triangles that run along their shared edge in the same
// direction disagree about inside: such meshes are refused in solid mode.
TEST(VoxelizerReference, InconsistentOrientationIsNamed)
{
    Mesh tet;
    tet.positions = {DVec3(0, 0, 0), DVec3(4, 0, 0), DVec3(0, 4, 0), DVec3(0, 0, 4)};
    tet.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
    EXPECT_EQ(checkClosedMesh(tet).problem(), "");
    tet.triangles[2] = {1, 3, 2}; // one face flipped: its three edges now agree with their neighbours' directions
    EXPECT_EQ(checkClosedMesh(tet).problem(), "3 inconsistently oriented edges");
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(-1.0));
    g.extent = CoordBBox::fromDim(8, 8, 8);
    try {
        voxelizeSolid(tet, g);
        ADD_FAILURE() << "an inconsistently oriented mesh was filled";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("3 inconsistently oriented edges"), std::string::npos) << e.what();
    }
}

// Our closed-mesh check (edge uses counted by vertex position, so it can name
// "223 boundary edges" on any soup) against CGAL's Polygon_mesh_processing on
// every shared mesh: where CGAL can make a polygon mesh of the soup (after
// merging duplicate points, as we weld), that soup is manifold and
// consistently oriented, so we must find no non-manifold and no inconsistent
// edge, exactly CGAL's border edges as boundary edges, and call it closed
// exactly when CGAL::is_closed does.  (Soups CGAL cannot make a mesh of —
// non-manifold edges or vertices, degenerate faces — are counted, not
// compared: a pinched vertex still bounds a volume for the column-parity fill.)
TEST(VoxelizerReference, ClosedCheckAgreesWithCgalPolygonMeshProcessing)
{
    REQUIRE_SHARED(root, "meshes");
    namespace PMP = CGAL::Polygon_mesh_processing;
    using Point = K::Point_3;
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    int compared = 0, closedBoth = 0, openBoth = 0, notPolygonMesh = 0;
    for (const std::string& file : files) {
        Mesh mesh;
        try {
            mesh = loadMesh(file);
        } catch (const Error&) {
            continue; // unreadable files are the loaders' tests' business
        }
        if (mesh.triangles.empty() || mesh.triangles.size() > 300000) continue; // the biggest scans: time
        const ClosedMeshCheck ours = checkClosedMesh(mesh);
        std::vector<Point> points;
        for (const DVec3& p : mesh.positions) points.emplace_back(p.x, p.y, p.z);
        std::vector<std::vector<size_t>> polygons;
        for (const auto& t : mesh.triangles) polygons.push_back({t[0], t[1], t[2]});
        PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
        const bool degenerate = std::any_of(polygons.begin(), polygons.end(), [](const std::vector<size_t>& p) {
            return p[0] == p[1] || p[1] == p[2] || p[0] == p[2];
        });
        if (degenerate || !PMP::is_polygon_soup_a_polygon_mesh(polygons)) {
            ++notPolygonMesh;
            continue;
        }
        CGAL::Surface_mesh<Point> sm;
        PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
        uint64_t border = 0;
        for (auto e : sm.edges()) border += sm.is_border(e) ? 1 : 0;
        EXPECT_EQ(ours.nonManifoldEdges, 0u) << file;
        EXPECT_EQ(ours.inconsistentEdges, 0u) << file;
        EXPECT_EQ(ours.boundaryEdges, border) << file;
        EXPECT_EQ(ours.problem().empty(), CGAL::is_closed(sm)) << file << ": " << ours.problem();
        ++compared;
        (CGAL::is_closed(sm) ? closedBoth : openBoth)++;
    }
    std::printf("[ info ] %d meshes compared with CGAL (%d closed, %d open), %d not a polygon mesh for CGAL\n",
                compared, closedBoth, openBoth, notPolygonMesh);
    EXPECT_GE(compared, 5);
    EXPECT_GE(closedBoth, 1);
    EXPECT_GE(openBoth, 1);
}
