// test_winding_number.cpp — the winding-number hierarchy against the direct
// sum, its error bound, the orientation repair, and the solid voxelizer's
// winding path on open, flipped, nested and real meshes.
#include "test_util.h"

#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/orientation.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/winding_number.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <random>
#include <set>
#include <tuple>

using namespace vdbvox;

namespace {

/// The sphere without the triangles whose centroid has y > cut * r: an open bowl.
Mesh bowl(const DVec3& c, double r, double cut)
{
    Mesh m = test::uvSphere(c, r, 24, 48);
    std::vector<std::array<uint32_t, 3>> kept;
    for (const auto& t : m.triangles) {
        const DVec3 centroid = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
        if (centroid.y - c.y <= cut * r) kept.push_back(t);
    }
    m.triangles = kept;
    m.triangleMaterial.assign(kept.size(), -1);
    return m;
}

std::vector<DVec3> randomPoints(size_t n, const DVec3& lo, const DVec3& hi, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<DVec3> out(n);
    for (DVec3& p : out) p = lo + DVec3(u(rng), u(rng), u(rng)) * (hi - lo);
    return out;
}

} // namespace

// The hierarchy's value stays within its own bound of the direct sum, and the
// bound is what it claims (a break in the expansion or the bound fails this).
TEST(WindingNumber, HierarchyMatchesTheDirectSumWithinItsBound)
{
    for (const double cut : {2.0, 0.5, -0.3}) { // closed, a bowl, a shallow cap
        const Mesh m = bowl(DVec3(0.0), 10.0, cut);
        const WindingNumber wn = WindingNumber::fromTriangles(m.positions, m.triangles);
        double worst2 = 0.0, worst8 = 0.0;
        for (const DVec3& q : randomPoints(2000, DVec3(-15.0), DVec3(15.0), 7)) {
            const double exact = wn.exact(q);
            for (const double beta : {2.0, 8.0}) {
                const WindingValue v = wn.evaluate(q, beta);
                const double err = std::abs(v.w - exact);
                ASSERT_LE(err, v.bound + 1e-9) << "beta " << beta << " at " << q.x << "," << q.y << "," << q.z;
                (beta == 2.0 ? worst2 : worst8) = std::max(beta == 2.0 ? worst2 : worst8, err);
            }
        }
        EXPECT_LT(worst2, 1e-2) << "cut " << cut;
        EXPECT_LT(worst8, 1e-4) << "cut " << cut;
        std::printf("cut %.1f: worst error beta 2 %.2e, beta 8 %.2e\n", cut, worst2, worst8);
    }
}

TEST(WindingNumber, ClosedMeshIsOneInsideAndZeroOutside)
{
    const Mesh m = test::uvSphere(DVec3(1.0, 2.0, 3.0), 5.0, 16, 32);
    const WindingNumber wn = WindingNumber::fromTriangles(m.positions, m.triangles);
    EXPECT_NEAR(wn.exact(DVec3(1.0, 2.0, 3.0)), 1.0, 1e-9);
    EXPECT_NEAR(wn.evaluate(DVec3(1.0, 2.0, 3.0)).w, 1.0, 1e-2);
    EXPECT_NEAR(wn.evaluate(DVec3(1.0, 2.0, 7.5)).w, 1.0, 5e-3); // beta 2: errors up to ~4e-3
    EXPECT_NEAR(wn.evaluate(DVec3(1.0, 2.0, 8.5)).w, 0.0, 5e-3);
    EXPECT_NEAR(wn.evaluate(DVec3(40.0, -3.0, 2.0)).w, 0.0, 1e-6);
    EXPECT_EQ(wn.rayCrossings(DVec3(1.0, 2.0, 3.0), glm::normalize(DVec3(0.3, 0.2, 1.0)), 0.0), 1u);
    EXPECT_EQ(wn.rayCrossings(DVec3(1.0, 2.0, -9.0), glm::normalize(DVec3(0.01, 0.02, 1.0)), 0.0), 2u);
}

// An oriented point cloud on a sphere (area pi r^2 / k per point from its
// spacing) gives 1 inside and 0 outside, away from the points.
TEST(WindingNumber, OrientedPointCloud)
{
    std::vector<DVec3> p, n;
    const int rings = 60, segments = 120;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const double th = kPi * (i + 0.5) / rings, ph = 2 * kPi * j / segments;
            const DVec3 d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            p.push_back(10.0 * d);
            n.push_back(d);
        }
    // Each point stands for its ring's share of the sphere's area.
    std::vector<double> areas(p.size());
    for (size_t i = 0; i < p.size(); ++i) {
        const double th = kPi * (double(i / segments) + 0.5) / rings;
        areas[i] = 2.0 * kPi * 100.0 * std::sin(th) * (kPi / rings) / segments;
    }
    const WindingNumber wn = WindingNumber::fromPoints(p, n, areas);
    EXPECT_NEAR(wn.evaluate(DVec3(0.0)).w, 1.0, 0.02);
    EXPECT_NEAR(wn.evaluate(DVec3(5.0, 1.0, 2.0)).w, 1.0, 0.02);
    EXPECT_NEAR(wn.evaluate(DVec3(15.0, 1.0, 2.0)).w, 0.0, 0.02);
}

// Flipped faces, a globally inverted mesh and duplicates are repaired; an
// inner shell faces in (a hollow ball) whichever way it was wound.
TEST(Orientation, RepairFacesEveryPatchOut)
{
    const Mesh sphere = test::uvSphere(DVec3(0.0), 10.0, 16, 32);
    auto volume = [](const OrientedSoup& s) {
        double v = 0.0;
        for (const auto& t : s.triangles)
            v += glm::dot(s.positions[t[0]], glm::cross(s.positions[t[1]], s.positions[t[2]])) / 6.0;
        return v;
    };
    OrientationRepair rep;
    const double v0 = volume(orientOutward(sphere, &rep));
    EXPECT_GT(v0, 4000.0);
    EXPECT_EQ(rep.summary(), "");

    Mesh shuffled = sphere;
    std::mt19937 rng(3);
    for (auto& t : shuffled.triangles)
        if (rng() % 3 == 0) std::swap(t[1], t[2]);
    shuffled.triangles.push_back(shuffled.triangles[5]); // a duplicate
    std::array<uint32_t, 3> opposite = shuffled.triangles[9];
    std::swap(opposite[1], opposite[2]);
    shuffled.triangles.push_back(opposite); // a duplicate wound the other way
    const OrientedSoup fixed = orientOutward(shuffled, &rep);
    EXPECT_NEAR(volume(fixed), v0, 1e-6 * v0);
    EXPECT_EQ(rep.duplicateTriangles, 2u);
    EXPECT_GT(rep.reorientedTriangles, 0u);

    Mesh inverted = test::uvSphere(DVec3(0.0), 10.0, 16, 32, true);
    const OrientedSoup outward = orientOutward(inverted, &rep);
    EXPECT_NEAR(volume(outward), v0, 1e-6 * v0);
    EXPECT_EQ(rep.flippedPatches, 1u);

    for (const bool innerInward : {false, true}) {
        Mesh nested = sphere;
        const Mesh inner = test::uvSphere(DVec3(0.0), 5.0, 16, 32, innerInward);
        const uint32_t base = uint32_t(nested.positions.size());
        nested.positions.insert(nested.positions.end(), inner.positions.begin(), inner.positions.end());
        for (auto t : inner.triangles) nested.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
        const OrientedSoup hollow = orientOutward(nested, &rep);
        const double shell = v0 * (1.0 - 0.125); // the inner sphere's volume is 1/8 of the outer one's
        EXPECT_NEAR(volume(hollow), shell, 1e-3 * shell) << "inner shell wound " << (innerInward ? "in" : "out");
        EXPECT_EQ(rep.patches, 2u);
    }
}

// ---- The winding path of the solid voxelizer --------------------------------

namespace {

std::set<std::tuple<int, int, int>> coords(const VoxelRecords& v)
{
    std::set<std::tuple<int, int, int>> s;
    for (const auto& r : v) s.insert({r.coord.x, r.coord.y, r.coord.z});
    return s;
}

/// Voxels in exactly one of the two sets.
std::vector<std::tuple<int, int, int>> difference(const VoxelRecords& a, const VoxelRecords& b)
{
    const auto sa = coords(a), sb = coords(b);
    std::vector<std::tuple<int, int, int>> out;
    std::set_symmetric_difference(sa.begin(), sa.end(), sb.begin(), sb.end(), std::back_inserter(out));
    return out;
}

GridPlacement unitGrid(int n)
{
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(n, n, n);
    return g;
}

Mesh withoutTriangles(Mesh m, const std::vector<size_t>& drop)
{
    std::vector<std::array<uint32_t, 3>> kept;
    for (size_t t = 0; t < m.triangles.size(); ++t)
        if (std::find(drop.begin(), drop.end(), t) == drop.end()) kept.push_back(m.triangles[t]);
    m.triangles = kept;
    m.triangleMaterial.assign(kept.size(), -1);
    return m;
}

} // namespace

// On a closed mesh the winding path gives the exact path's voxels (its
// predictions are exact there), and auto picks the exact path.
TEST(WindingSolid, ClosedMeshEqualsTheExactPath)
{
    const Mesh m = test::uvSphere(DVec3(24.3, 23.9, 24.6), 19.0, 32, 64);
    SolidReport exactReport, windingReport;
    const auto exact = voxelizeSolid(m, unitGrid(48), nullptr, 2, SolidMethod::Auto, &exactReport);
    const auto winding = voxelizeSolid(m, unitGrid(48), nullptr, 2, SolidMethod::Winding, &windingReport);
    EXPECT_EQ(exactReport.method, SolidMethod::Exact);
    EXPECT_EQ(exactReport.reason, "closed and consistently oriented: inside by exact parity");
    EXPECT_EQ(windingReport.method, SolidMethod::Winding);
    EXPECT_GT(exact.size(), 20000u);
    EXPECT_LE(double(difference(exact, winding).size()), 1e-4 * double(exact.size()));
}

// One triangle missing: the auto path says why it takes the winding number,
// and the solid differs from the closed one only next to the hole.
TEST(WindingSolid, AHoleChangesOnlyVoxelsNextToIt)
{
    const Mesh closed = test::uvSphere(DVec3(24.3, 23.9, 24.6), 19.0, 32, 64);
    const size_t hole = 700;
    const Mesh open = withoutTriangles(closed, {hole});
    SolidReport report;
    const auto exact = voxelizeSolid(closed, unitGrid(48), nullptr, 2);
    const auto winding = voxelizeSolid(open, unitGrid(48), nullptr, 2, SolidMethod::Auto, &report);
    EXPECT_EQ(report.method, SolidMethod::Winding);
    EXPECT_EQ(report.reason, "3 boundary edges: inside by winding number");
    const auto& t = closed.triangles[hole];
    const DVec3 c = (closed.positions[t[0]] + closed.positions[t[1]] + closed.positions[t[2]]) / 3.0;
    for (const auto& [x, y, z] : difference(exact, winding))
        EXPECT_LT(glm::length(DVec3(x + 0.5, y + 0.5, z + 0.5) - c), 3.0) << x << "," << y << "," << z;
    EXPECT_EQ(exact.size(), winding.size());
}

// Globally inverted, and a third of the faces flipped at random (plus a
// hole, so the auto path cannot take parity): the same solid.
TEST(WindingSolid, FlippedAndShuffledOrientationsGiveTheSameSolid)
{
    const Mesh closed = test::uvSphere(DVec3(24.3, 23.9, 24.6), 19.0, 32, 64);
    const auto exact = voxelizeSolid(closed, unitGrid(48), nullptr, 2);
    const Mesh inverted = test::uvSphere(DVec3(24.3, 23.9, 24.6), 19.0, 32, 64, true);
    EXPECT_TRUE(difference(exact, voxelizeSolid(inverted, unitGrid(48), nullptr, 2, SolidMethod::Winding)).empty());
    Mesh shuffled = closed;
    std::mt19937 rng(11);
    for (auto& t : shuffled.triangles)
        if (rng() % 3 == 0) std::swap(t[1], t[2]);
    SolidReport report;
    const auto fixed = voxelizeSolid(shuffled, unitGrid(48), nullptr, 2, SolidMethod::Auto, &report);
    EXPECT_EQ(report.method, SolidMethod::Winding);
    EXPECT_GT(report.repair.reorientedTriangles, 0u);
    EXPECT_TRUE(difference(exact, fixed).empty());
}

// A hollow ball: the inner shell faces in whichever way it was wound, so the
// winding path gives the parity path's hollow (an outer hole forces winding).
TEST(WindingSolid, NestedShellsAreHollowForEitherInnerWinding)
{
    const Mesh outer = test::uvSphere(DVec3(24.3, 23.9, 24.6), 19.0, 32, 64);
    for (const bool innerInward : {false, true}) {
        Mesh nested = outer;
        const Mesh inner = test::uvSphere(DVec3(24.3, 23.9, 24.6), 9.0, 16, 32, innerInward);
        const uint32_t base = uint32_t(nested.positions.size());
        nested.positions.insert(nested.positions.end(), inner.positions.begin(), inner.positions.end());
        for (auto t : inner.triangles) nested.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
        nested.triangleMaterial.assign(nested.triangles.size(), -1);
        const auto parity = voxelizeSolid(nested, unitGrid(48), nullptr, 2); // closed: exact, hollow
        const auto winding = voxelizeSolid(nested, unitGrid(48), nullptr, 2, SolidMethod::Winding);
        EXPECT_TRUE(difference(parity, winding).empty()) << "inner wound " << (innerInward ? "in" : "out");
        EXPECT_EQ(coords(winding).count({24, 23, 24}), 0u) << "the centre must be hollow";
    }
}

// An open bowl against the direct sum at every voxel centre: no disagreement
// outside a band of 0.01 around w = 0.5 (the film across the opening).
TEST(WindingSolid, OpenBowlMatchesTheDirectWindingNumber)
{
    const Mesh open = bowl(DVec3(24.3, 23.9, 24.6), 19.0, 0.4);
    const auto solid = coords(voxelizeSolid(open, unitGrid(48), nullptr, 2, SolidMethod::Auto));
    const WindingNumber wn = WindingNumber::fromTriangles(open.positions, open.triangles);
    size_t inside = 0, disagree = 0, band = 0;
    for (int x = 0; x < 48; ++x)
        for (int y = 0; y < 48; ++y)
            for (int z = (x + y) % 3; z < 48; z += 3) { // a third of the voxels, every column
                const double w = wn.exact(DVec3(x + 0.5, y + 0.5, z + 0.5));
                if (std::abs(w - 0.5) < 0.01) {
                    ++band;
                    continue;
                }
                inside += w >= 0.5;
                disagree += (w >= 0.5) != (solid.count({x, y, z}) > 0);
            }
    EXPECT_GT(inside, 5000u); // the film closes the bowl: most of the ball is inside
    EXPECT_EQ(disagree, 0u);
    EXPECT_LT(band, 100u);
}

// The armadillo with ~1% of its triangles removed in a few patches: within
// 0.5% of the intact mesh's exact solid.
TEST(WindingSolid, ArmadilloWithHolesIsWithinHalfAPercent)
{
    REQUIRE_SHARED(path, "meshes/stanford/armadillo/libigl_armadillo.obj");
    const Mesh intact = loadMesh(path);
    const GridPlacement g = placeGrid(intact, 128);
    const auto exact = voxelizeSolid(intact, g, nullptr, 2);
    // Five patches: the triangles nearest five seeds, 0.2% of them each.
    Mesh damaged = intact;
    std::vector<char> drop(intact.triangles.size(), 0);
    const size_t perPatch = intact.triangles.size() / 500;
    for (size_t seed : {size_t(11), intact.triangles.size() / 5, intact.triangles.size() / 2,
                        intact.triangles.size() * 3 / 4, intact.triangles.size() - 3}) {
        const auto& s = intact.triangles[seed];
        const DVec3 c = intact.positions[s[0]];
        std::vector<std::pair<double, size_t>> byDistance;
        for (size_t t = 0; t < intact.triangles.size(); ++t)
            byDistance.push_back({glm::length(intact.positions[intact.triangles[t][0]] - c), t});
        std::partial_sort(byDistance.begin(), byDistance.begin() + std::ptrdiff_t(perPatch), byDistance.end());
        for (size_t i = 0; i < perPatch; ++i) drop[byDistance[i].second] = 1;
    }
    damaged.triangles.clear();
    for (size_t t = 0; t < intact.triangles.size(); ++t)
        if (!drop[t]) damaged.triangles.push_back(intact.triangles[t]);
    damaged.triangleMaterial.assign(damaged.triangles.size(), -1);
    SolidReport report;
    const auto winding = voxelizeSolid(damaged, g, nullptr, 2, SolidMethod::Auto, &report);
    EXPECT_EQ(report.method, SolidMethod::Winding);
    const double differ = double(difference(exact, winding).size());
    EXPECT_LT(differ, 0.005 * double(exact.size())) << differ << " of " << exact.size();
}

// The open Stanford bunny (5 holes in its base): no hollow interior — every
// voxel the surface encloses is solid — and the direct sum agrees on samples.
TEST(WindingSolid, OpenBunnyHasNoHollowInterior)
{
    REQUIRE_SHARED(path, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh bunny = loadMesh(path);
    const GridPlacement g = placeGrid(bunny, 96);
    SolidReport report;
    const auto solidVoxels = voxelizeSolid(bunny, g, nullptr, 2, SolidMethod::Auto, &report);
    EXPECT_EQ(report.method, SolidMethod::Winding);
    const int nx = g.extent.dim(0), ny = g.extent.dim(1), nz = g.extent.dim(2);
    auto idx = [&](int x, int y, int z) { return (size_t(x) * ny + y) * nz + z; };
    auto dense = [&](const VoxelRecords& v) {
        std::vector<char> d(size_t(nx) * ny * nz, 0);
        for (const auto& r : v) d[idx(r.coord.x, r.coord.y, r.coord.z)] = 1;
        return d;
    };
    const std::vector<char> solid = dense(solidVoxels), surface = dense(voxelizeSurface(bunny, g, nullptr, 2));
    // Flood the outside from the grid's corner through non-surface voxels.
    std::vector<char> outside(size_t(nx) * ny * nz, 0);
    std::vector<std::array<int, 3>> stack{{0, 0, 0}};
    outside[0] = 1;
    while (!stack.empty()) {
        const auto [x, y, z] = stack.back();
        stack.pop_back();
        const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (const auto& o : d) {
            const int a = x + o[0], b = y + o[1], c = z + o[2];
            if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz || outside[idx(a, b, c)]) continue;
            if (surface[idx(a, b, c)]) continue;
            outside[idx(a, b, c)] = 1;
            stack.push_back({a, b, c});
        }
    }
    size_t enclosed = 0, hollow = 0;
    for (int x = 0; x < nx; ++x)
        for (int y = 0; y < ny; ++y)
            for (int z = 0; z < nz; ++z)
                if (!outside[idx(x, y, z)] && !surface[idx(x, y, z)]) {
                    ++enclosed;
                    hollow += solid[idx(x, y, z)] == 0;
                }
    EXPECT_EQ(hollow, 0u) << "of " << enclosed << " enclosed voxels";
    // Against the direct sum (O(F) per query) on 1500 voxels spread over the grid.
    std::vector<DVec3> index;
    for (const DVec3& p : bunny.positions) index.push_back(g.xform.worldToIndex(p));
    const WindingNumber wn = WindingNumber::fromTriangles(index, bunny.triangles);
    size_t disagree = 0, inside = 0;
    const size_t cells = size_t(nx) * ny * nz;
    for (size_t i = 0; i < cells; i += cells / 1500) {
        const int x = int(i / (size_t(ny) * nz)), y = int(i / nz % ny), z = int(i % nz);
        const double w = wn.exact(DVec3(x + 0.5, y + 0.5, z + 0.5));
        if (std::abs(w - 0.5) < 0.01) continue;
        inside += w >= 0.5;
        disagree += (w >= 0.5) != (solid[idx(x, y, z)] != 0);
    }
    EXPECT_GT(inside, 150u);
    EXPECT_EQ(disagree, 0u);
}

// Every mesh of the shared collection becomes a solid, or is refused with a
// sentence; nothing crashes (the winding path takes every open one).
TEST(WindingSolid, EverySharedMeshBecomesASolidOrAClearRefusal)
{
    REQUIRE_SHARED(root, "meshes");
    size_t files = 0, solids = 0, winding = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
        if (!entry.is_regular_file() || !isMeshFile(entry.path().string())) continue;
        ++files;
        try {
            const Mesh m = loadMesh(entry.path().string());
            SolidReport report;
            const auto v = voxelizeSolid(m, placeGrid(m, 40), nullptr, 2, SolidMethod::Auto, &report);
            solids += !v.empty();
            winding += report.method == SolidMethod::Winding;
            EXPECT_FALSE(report.reason.empty());
        } catch (const Error& e) {
            EXPECT_GT(std::strlen(e.what()), 20u) << entry.path();
        }
    }
    EXPECT_GT(files, 50u);
    EXPECT_GT(solids, files * 9 / 10) << winding << " by winding number";
    EXPECT_GT(winding, 10u);
}
