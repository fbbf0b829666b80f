// winding_solid.cpp — the solid of any triangle mesh by generalized winding
// number, decided per column stretch between surface crossings (host, TBB).
#include "column_crossings.h"
#include "winding_fill.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/orientation.h"
#include "vdbvox/mesh/winding_number.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace vdbvox {

namespace {

/// Edges of the soup not used exactly once in each direction: boundaries,
/// non-manifold edges and windings the repair could not reconcile.
std::vector<std::array<uint32_t, 2>> featureEdges(const OrientedSoup& soup)
{
    std::vector<std::pair<uint64_t, int8_t>> uses; // (edge key, +1 forward / -1 backward)
    uses.reserve(3 * soup.triangles.size());
    for (const auto& t : soup.triangles)
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = t[size_t(e)], b = t[size_t((e + 1) % 3)];
            uses.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), int8_t(a < b ? 1 : -1)});
        }
    std::sort(uses.begin(), uses.end());
    std::vector<std::array<uint32_t, 2>> out;
    for (size_t i = 0; i < uses.size();) {
        size_t j = i;
        int balance = 0;
        while (j < uses.size() && uses[j].first == uses[i].first) balance += uses[j++].second;
        if (j - i != 2 || balance != 0)
            out.push_back({uint32_t(uses[i].first >> 32), uint32_t(uses[i].first & 0xffffffffu)});
        i = j;
    }
    return out;
}

} // namespace

std::vector<VoxelRecord> voxelizeSolidByWinding(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats,
                                                int threads, SolidReport& report)
{
    const Stopwatch sw;
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    OrientedSoup soup;
    arena.execute([&] { soup = orientOutward(mesh, &report.repair, threads); });
    VDBVOX_CHECK(!soup.triangles.empty(), "every triangle is degenerate (two corners at one position), so there is "
                                          "no surface to take the inside of");
    double area = 0.0;
    for (const auto& t : soup.triangles)
        area += glm::length(
            glm::cross(soup.positions[t[1]] - soup.positions[t[0]], soup.positions[t[2]] - soup.positions[t[0]]));
    VDBVOX_CHECK(area > 0.0, "every triangle has zero area (its corners lie on one line), so there is no surface to "
                             "take the inside of");
    // The hierarchy in index space, where the queries are (the winding number
    // does not change under the grid's scale and shift).
    Mesh repaired; // the soup in world space, for the column crossings below
    repaired.positions = soup.positions;
    for (DVec3& p : soup.positions) p = placement.xform.worldToIndex(p);
    const WindingNumber tree = WindingNumber::fromTriangles(soup.positions, soup.triangles);
    DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& t : soup.triangles)
        for (uint32_t i : t) {
            lo = glm::min(lo, soup.positions[i]);
            hi = glm::max(hi, soup.positions[i]);
        }
    // The crossings of the repaired soup (their jumps follow its winding),
    // coloured by the triangles' materials.
    repaired.triangles = soup.triangles;
    repaired.materials = mesh.materials;
    repaired.triangleMaterial.resize(soup.triangles.size(), -1);
    for (size_t t = 0; t < soup.triangles.size(); ++t)
        if (soup.source[t] < mesh.triangleMaterial.size())
            repaired.triangleMaterial[t] = mesh.triangleMaterial[soup.source[t]];
    const std::vector<ColumnCrossing> crossings = columnCrossings(repaired, placement, arena);
    const int64_t ny = placement.extent.dim(1);
    auto boundaries = [&](int32_t x, int32_t y, std::vector<StretchBoundary>& out) {
        const uint64_t column = uint64_t(x) * uint64_t(ny) + uint64_t(y);
        auto it = std::lower_bound(crossings.begin(), crossings.end(), column,
                                   [](const ColumnCrossing& c, uint64_t col) { return c.column < col; });
        // A crossing at height h separates the centres below h from those at or above it.
        for (; it != crossings.end() && it->column == column; ++it)
            out.push_back({int32_t(std::ceil(it->z - 0.5)), it->colour, false, it->jump});
    };
    // Columns near a feature edge (a boundary, non-manifold or inconsistent
    // edge), where w varies fast next to the surface, are not predicted.
    const CoordBBox& ext = placement.extent;
    const int64_t nx = ext.dim(0);
    std::vector<uint8_t> nearFeature(size_t(nx * ny), 0);
    const std::vector<std::array<uint32_t, 2>> features = featureEdges(soup);
    constexpr double kFeatureRadius = 2.0; // voxels, in the xy projection
    for (const auto& e : features) {
        const DVec3 &a = soup.positions[e[0]], &b = soup.positions[e[1]];
        const int64_t x0 = std::max<int64_t>(0, int64_t(std::floor(std::min(a.x, b.x) - kFeatureRadius)));
        const int64_t x1 = std::min<int64_t>(nx - 1, int64_t(std::floor(std::max(a.x, b.x) + kFeatureRadius)));
        const int64_t y0 = std::max<int64_t>(0, int64_t(std::floor(std::min(a.y, b.y) - kFeatureRadius)));
        const int64_t y1 = std::min<int64_t>(ny - 1, int64_t(std::floor(std::max(a.y, b.y) + kFeatureRadius)));
        const glm::dvec2 pa(a.x, a.y), ab(b.x - a.x, b.y - a.y);
        const double len2 = glm::dot(ab, ab);
        for (int64_t x = x0; x <= x1; ++x)
            for (int64_t y = y0; y <= y1; ++y) {
                const glm::dvec2 q(x + 0.5, y + 0.5);
                const double t = len2 > 0.0 ? std::clamp(glm::dot(q - pa, ab) / len2, 0.0, 1.0) : 0.0;
                const glm::dvec2 d = q - (pa + t * ab);
                if (glm::dot(d, d) <= kFeatureRadius * kFeatureRadius) nearFeature[size_t(x * ny + y)] = 1;
            }
    }
    auto predictable = [&](int32_t x, int32_t y) { return nearFeature[size_t(int64_t(x) * ny + y)] == 0; };
    WindingFillResult fill = fillByWinding(tree, placement.extent, lo, hi, boundaries, predictable, arena);
    fill.counters.reportTo(report);
    report.featureEdges = features.size();
    if (stats) {
        stats->triangles = mesh.triangles.size();
        stats->voxels = fill.voxels.size();
        stats->candidateTests = crossings.size();
        stats->milliseconds = sw.milliseconds();
    }
    return std::move(fill.voxels);
}

} // namespace vdbvox
