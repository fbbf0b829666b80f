// orientation.cpp — welding, duplicate removal, patch-consistent winding and
// outward facing by ray parity (host, TBB).
#include "vdbvox/mesh/orientation.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/radix_sort.h"
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/winding_number.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

std::string OrientationRepair::summary() const
{
    std::string s;
    auto add = [&](uint64_t n, const char* one, const char* many) {
        if (n) s += detail::concat(s.empty() ? "" : ", ", n, n == 1 ? one : many);
    };
    add(duplicateTriangles, " duplicate face dropped", " duplicate faces dropped");
    add(degenerateTriangles, " degenerate face dropped", " degenerate faces dropped");
    add(reorientedTriangles, " triangle re-wound to match its patch", " triangles re-wound to match their patch");
    if (flippedPatches)
        s += detail::concat(s.empty() ? "" : ", ", flippedPatches, " of ", patches,
                            patches == 1 ? " patch" : " patches", " turned to face out (", flippedTriangles,
                            flippedTriangles == 1 ? " triangle)" : " triangles)");
    return s;
}

namespace {

struct EdgeUse {
    uint64_t key;      ///< (lower vertex << 32) | higher vertex
    uint32_t triangle; ///< which triangle uses it
    bool forward;      ///< runs from the lower to the higher vertex
};

} // namespace

OrientedSoup orientOutward(const Mesh& mesh, OrientationRepair* report, int threads)
{
    OrientationRepair rep;
    OrientedSoup soup;
    const std::vector<uint32_t> id = weldByPosition(mesh.positions, &soup.positions);
    // Drop degenerate and duplicate faces (first one kept).
    {
        std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> sorted;
        sorted.reserve(mesh.triangles.size());
        std::vector<std::array<uint32_t, 3>> welded;
        std::vector<uint32_t> weldedSource;
        welded.reserve(mesh.triangles.size());
        for (size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
            const auto& t = mesh.triangles[ti];
            const std::array<uint32_t, 3> w = {id[t[0]], id[t[1]], id[t[2]]};
            if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
                ++rep.degenerateTriangles;
                continue;
            }
            std::array<uint32_t, 3> s = w;
            std::sort(s.begin(), s.end());
            sorted.push_back({s, uint32_t(welded.size())});
            welded.push_back(w);
            weldedSource.push_back(uint32_t(ti));
        }
        tbb::parallel_sort(sorted.begin(), sorted.end());
        std::vector<char> keep(welded.size(), 1);
        for (size_t i = 1; i < sorted.size(); ++i)
            if (sorted[i].first == sorted[i - 1].first) {
                keep[sorted[i].second] = 0; // sorted by index within equal keys: the later copy goes
                ++rep.duplicateTriangles;
            }
        for (size_t i = 0; i < welded.size(); ++i)
            if (keep[i]) {
                soup.triangles.push_back(welded[i]);
                soup.source.push_back(weldedSource[i]);
            }
    }
    const size_t nTri = soup.triangles.size();

    // Step 1: consistent winding across manifold edges.
    std::vector<EdgeUse> uses;
    uses.reserve(3 * nTri);
    for (size_t t = 0; t < nTri; ++t)
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = soup.triangles[t][size_t(e)], b = soup.triangles[t][size_t((e + 1) % 3)];
            uses.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(t), a < b});
        }
    // By edge, then triangle: the uses were appended in triangle order and
    // the radix sort is stable.
    stableRadixSort(uses, [](const EdgeUse& u) { return u.key; });
    // Neighbours across manifold edges, with whether the two must differ in
    // flip state (they run along the edge in the same direction).
    std::vector<uint32_t> degree(nTri + 1, 0);
    for (size_t i = 0; i < uses.size();) {
        size_t j = i;
        while (j < uses.size() && uses[j].key == uses[i].key) ++j;
        if (j - i == 2) {
            ++degree[uses[i].triangle];
            ++degree[uses[i + 1].triangle];
        }
        i = j;
    }
    std::vector<uint32_t> start(nTri + 1, 0);
    for (size_t t = 0; t < nTri; ++t) start[t + 1] = start[t] + degree[t];
    std::vector<std::pair<uint32_t, bool>> neighbours(start[nTri]);
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < uses.size();) {
        size_t j = i;
        while (j < uses.size() && uses[j].key == uses[i].key) ++j;
        if (j - i == 2) {
            const bool differ = uses[i].forward == uses[i + 1].forward;
            neighbours[fill[uses[i].triangle]++] = {uses[i + 1].triangle, differ};
            neighbours[fill[uses[i + 1].triangle]++] = {uses[i].triangle, differ};
        }
        i = j;
    }
    std::vector<uint8_t> flip(nTri, 0);
    std::vector<uint32_t> patchOf(nTri, UINT32_MAX);
    std::vector<uint32_t> patchStart; // triangles of patch p: patchMembers[patchStart[p] .. patchStart[p+1])
    std::vector<uint32_t> patchMembers;
    patchMembers.reserve(nTri);
    for (size_t seed = 0; seed < nTri; ++seed) {
        if (patchOf[seed] != UINT32_MAX) continue;
        const uint32_t patch = uint32_t(patchStart.size());
        patchStart.push_back(uint32_t(patchMembers.size()));
        patchOf[seed] = patch;
        patchMembers.push_back(uint32_t(seed));
        for (size_t k = patchStart.back(); k < patchMembers.size(); ++k) { // breadth first over the members list
            const uint32_t t = patchMembers[k];
            for (uint32_t n = start[t]; n < start[t + 1]; ++n) {
                const auto [u, differ] = neighbours[n];
                if (patchOf[u] != UINT32_MAX) continue; // a conflict (Moebius-like) keeps the first decision
                patchOf[u] = patch;
                flip[u] = uint8_t(flip[t] ^ (differ ? 1 : 0));
                patchMembers.push_back(u);
            }
        }
    }
    patchStart.push_back(uint32_t(patchMembers.size()));
    const size_t patches = patchStart.size() - 1;
    rep.patches = patches;
    // A patch keeps the winding of most of its area.
    auto area = [&](uint32_t t) {
        const auto& tri = soup.triangles[t];
        return 0.5 * glm::length(glm::cross(soup.positions[tri[1]] - soup.positions[tri[0]],
                                            soup.positions[tri[2]] - soup.positions[tri[0]]));
    };
    for (size_t p = 0; p < patches; ++p) {
        double flipped = 0.0, total = 0.0;
        for (uint32_t k = patchStart[p]; k < patchStart[p + 1]; ++k) {
            const double a = area(patchMembers[k]);
            total += a;
            if (flip[patchMembers[k]]) flipped += a;
        }
        if (flipped > total - flipped)
            for (uint32_t k = patchStart[p]; k < patchStart[p + 1]; ++k) flip[patchMembers[k]] ^= 1;
    }
    for (size_t t = 0; t < nTri; ++t)
        if (flip[t]) {
            std::swap(soup.triangles[t][1], soup.triangles[t][2]);
            ++rep.reorientedTriangles;
        }

    // Step 2: each patch faces out by ray parity.
    soup.hierarchy.emplace(WindingNumber::fromTriangles(soup.positions, soup.triangles));
    const WindingNumber& rays = *soup.hierarchy;
    DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const DVec3& p : soup.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const double diag = glm::length(hi - lo);
    std::vector<uint8_t> turn(patches, 0);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), patches, [&](size_t p) {
            // The patch's largest triangles cast the rays: their centroids are
            // the farthest from edges, where a ray could graze a neighbour.
            constexpr size_t kSamples = 7;
            std::vector<std::pair<double, uint32_t>> bySize;
            for (uint32_t k = patchStart[p]; k < patchStart[p + 1]; ++k)
                bySize.push_back({area(patchMembers[k]), patchMembers[k]});
            const size_t n = std::min(kSamples, bySize.size());
            std::partial_sort(bySize.begin(), bySize.begin() + std::ptrdiff_t(n), bySize.end(),
                              [](const auto& a, const auto& b) {
                                  return a.first > b.first || (a.first == b.first && a.second < b.second);
                              });
            double keep = 0.0, turnVotes = 0.0;
            for (size_t s = 0; s < n; ++s) {
                const auto& tri = soup.triangles[bySize[s].second];
                const DVec3 &a = soup.positions[tri[0]], &b = soup.positions[tri[1]], &c = soup.positions[tri[2]];
                const DVec3 cross = glm::cross(b - a, c - a);
                const double len = glm::length(cross);
                if (!(len > 0.0)) continue;
                const DVec3 normal = cross / len, centroid = (a + b + c) / 3.0;
                // A fixed, slightly skewed tilt keeps the ray off axis-aligned edges and vertices.
                const DVec3 tilt = glm::normalize(DVec3(0.0123, -0.0271, 0.0187) * double(s + 1) + DVec3(1e-3));
                const double minT = 1e-9 * diag;
                for (const double side : {1.0, -1.0}) {
                    const DVec3 dir = glm::normalize(side * normal + 0.05 * tilt);
                    const bool even = rays.rayCrossings(centroid, dir, minT) % 2 == 0;
                    // Front (+normal) escaping evenly, or the back side oddly: facing out.
                    ((side > 0.0) == even ? keep : turnVotes) += bySize[s].first;
                }
            }
            turn[p] = turnVotes > keep ? 1 : 0;
        });
    });
    for (size_t p = 0; p < patches; ++p) {
        if (!turn[p]) continue;
        ++rep.flippedPatches;
        for (uint32_t k = patchStart[p]; k < patchStart[p + 1]; ++k) {
            auto& tri = soup.triangles[patchMembers[k]];
            std::swap(tri[1], tri[2]);
            flip[patchMembers[k]] ^= 1;
            ++rep.flippedTriangles;
        }
    }
    // The hierarchy's dipoles follow the winding: a changed soup needs its own.
    if (rep.reorientedTriangles || rep.flippedTriangles)
        soup.hierarchy.emplace(WindingNumber::fromTriangles(soup.positions, soup.triangles));
    // Feature edges of the final winding, from the sorted edge uses: a
    // triangle flipped by either step runs along each of its edges the
    // other way.
    for (size_t i = 0; i < uses.size();) {
        size_t j = i;
        int balance = 0;
        for (; j < uses.size() && uses[j].key == uses[i].key; ++j)
            balance += uses[j].forward != bool(flip[uses[j].triangle]) ? 1 : -1;
        if (j - i != 2 || balance != 0)
            soup.featureEdges.push_back({uint32_t(uses[i].key >> 32), uint32_t(uses[i].key & 0xffffffffu)});
        i = j;
    }
    if (report) *report = rep;
    return soup;
}

} // namespace vdbvox
