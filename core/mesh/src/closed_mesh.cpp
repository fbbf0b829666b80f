// closed_mesh.cpp — counting edge uses by welded position (host).
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace vdbvox {

std::string ClosedMeshCheck::problem() const
{
    std::string s;
    if (boundaryEdges) s += detail::concat(boundaryEdges, boundaryEdges == 1 ? " boundary edge" : " boundary edges");
    if (nonManifoldEdges)
        s += detail::concat(s.empty() ? "" : ", ", nonManifoldEdges,
                            nonManifoldEdges == 1 ? " non-manifold edge" : " non-manifold edges");
    if (inconsistentEdges)
        s +=
            detail::concat(s.empty() ? "" : ", ", inconsistentEdges,
                           inconsistentEdges == 1 ? " inconsistently oriented edge" : " inconsistently oriented edges");
    return s;
}

std::string ClosedMeshCheck::problemWithExamples() const
{
    std::string s = problem();
    if (s.empty() || examples.empty()) return s;
    auto point = [](const DVec3& p) { return detail::concat("(", p.x, ",", p.y, ",", p.z, ")"); };
    s += examples.size() == 1 ? " (the edge " : " (e.g. the edges ";
    for (size_t i = 0; i < examples.size(); ++i)
        s += (i ? ", " : "") + point(examples[i][0]) + "-" + point(examples[i][1]);
    return s + ")";
}

std::vector<uint32_t> weldByPosition(const std::vector<DVec3>& positions, std::vector<DVec3>* unique)
{
    struct Hash {
        size_t operator()(const DVec3& p) const
        {
            uint64_t h = 1469598103934665603ull;
            for (int a = 0; a < 3; ++a) {
                const double v = p[a] == 0.0 ? 0.0 : p[a]; // -0 and +0 weld, as they compare equal
                uint64_t bits;
                std::memcpy(&bits, &v, sizeof bits);
                h = (h ^ bits) * 1099511628211ull;
                h ^= h >> 29;
            }
            return size_t(h);
        }
    };
    std::unordered_map<DVec3, uint32_t, Hash> weld;
    weld.reserve(positions.size());
    std::vector<uint32_t> id(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) {
        const auto [it, added] = weld.emplace(positions[i], uint32_t(weld.size()));
        if (added && unique) unique->push_back(positions[i]);
        id[i] = it->second;
    }
    return id;
}

ClosedMeshCheck checkClosedMesh(const Mesh& mesh)
{
    // Weld by exact position so that split vertices do not look like holes.
    std::vector<DVec3> welded;
    const std::vector<uint32_t> id = weldByPosition(mesh.positions, &welded);
    struct Uses {
        uint32_t total = 0;
        uint32_t forward = 0; ///< uses running from the lower to the higher vertex id
    };
    std::unordered_map<uint64_t, Uses> uses;
    uses.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = id[t[size_t(e)]], b = id[t[size_t((e + 1) % 3)]];
            if (a == b) continue;
            const bool forward = a < b;
            if (!forward) std::swap(a, b);
            Uses& u = uses[(uint64_t(a) << 32) | b];
            ++u.total;
            u.forward += forward ? 1 : 0;
        }
    ClosedMeshCheck c;
    std::vector<uint64_t> offending;
    for (const auto& [edge, u] : uses) {
        const bool bad = u.total != 2 || u.forward != 1;
        if (u.total == 1) ++c.boundaryEdges;
        else if (u.total > 2) ++c.nonManifoldEdges;
        else if (u.forward != 1) ++c.inconsistentEdges; // both uses in the same direction
        if (bad) offending.push_back(edge);
    }
    // The examples in welded-vertex order (the order of first appearance in
    // the file), independent of the hash map's iteration order.
    constexpr size_t kExamples = 3;
    const size_t n = std::min(kExamples, offending.size());
    std::partial_sort(offending.begin(), offending.begin() + std::ptrdiff_t(n), offending.end());
    for (size_t i = 0; i < n; ++i)
        c.examples.push_back({welded[size_t(offending[i] >> 32)], welded[size_t(offending[i] & 0xffffffffu)]});
    return c;
}

} // namespace vdbvox
