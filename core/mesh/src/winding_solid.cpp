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

SolidRuns voxelizeSolidByWinding(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats, int threads,
                                 SolidReport& report)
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
    // The repair's hierarchy is in world space: queries at index-space
    // centres go through the grid's transform (the winding number and the
    // hierarchy's opening rule do not change under its scale and shift).
    const WindingNumber& tree = *soup.hierarchy;
    std::vector<DVec3> index(soup.positions.size()); // the soup in index space, where the columns are
    for (size_t i = 0; i < index.size(); ++i) index[i] = placement.xform.worldToIndex(soup.positions[i]);
    DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& t : soup.triangles)
        for (uint32_t i : t) {
            lo = glm::min(lo, index[i]);
            hi = glm::max(hi, index[i]);
        }
    Mesh repaired; // the soup in world space, for the column crossings below
    repaired.positions = soup.positions;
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
    const std::vector<std::array<uint32_t, 2>>& features = soup.featureEdges;
    constexpr double kFeatureRadius = 2.0; // voxels, in the xy projection
    for (const auto& e : features) {
        const DVec3 &a = index[e[0]], &b = index[e[1]];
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
    WindingFillResult fill =
        fillByWinding(tree, placement.xform, placement.extent, lo, hi, boundaries, predictable, arena);
    fill.counters.reportTo(report);
    report.featureEdges = features.size();
    if (stats) {
        stats->triangles = mesh.triangles.size();
        stats->voxels = fill.runs.voxelCount();
        stats->candidateTests = crossings.size();
        stats->milliseconds = sw.milliseconds();
    }
    return std::move(fill.runs);
}

} // namespace vdbvox
