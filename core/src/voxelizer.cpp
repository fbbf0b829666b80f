// voxelizer.cpp — conservative triangle/box surface voxelization (host).
#include "vdbvox/voxelizer.h"

#include "vdbvox/error.h"
#include "vdbvox/progress.h"
#include "vdbvox/stopwatch.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

GridPlacement placeGrid(const Mesh& mesh, int resolution, double voxelSize, int padding)
{
    VDBVOX_CHECK(padding >= 0 && padding <= 64, "padding must be 0..64 voxels, got ", padding);
    DVec3 lo, hi;
    mesh.bounds(lo, hi);
    const DVec3 size = hi - lo;
    const double longest = std::max({size.x, size.y, size.z});
    VDBVOX_CHECK(longest > 0.0 && std::isfinite(longest), "the mesh has no extent (all vertices coincide)");
    double vs = voxelSize;
    if (!(vs > 0.0)) {
        VDBVOX_CHECK(resolution >= 1 && resolution <= (1 << 20), "resolution must be 1..", 1 << 20, ", got ", resolution);
        vs = longest / resolution;
    }
    GridPlacement p;
    int64_t dims[3];
    for (int a = 0; a < 3; ++a) {
        dims[a] = std::max<int64_t>(1, int64_t(std::ceil(size[a] / vs - 1e-9))) + 2 * padding;
        VDBVOX_CHECK(dims[a] <= (int64_t(1) << 20), "the grid would need ", dims[a], " voxels along an axis (limit ",
                     1 << 20, "): use a larger --voxel-size");
    }
    // Centre the mesh in its grid, with `padding` voxels on each side.
    const DVec3 gridSize = DVec3(double(dims[0]), double(dims[1]), double(dims[2])) * vs;
    const DVec3 origin = (lo + hi) * 0.5 - gridSize * 0.5;
    p.xform = Transform(vs, origin);
    p.extent = CoordBBox::fromDim(int32_t(dims[0]), int32_t(dims[1]), int32_t(dims[2]));
    return p;
}

namespace {

/// Separating-axis test of a triangle against the closed unit cube centred at
/// the origin (half size 0.5), vertices already relative to the cube centre.
bool triangleTouchesBox(const DVec3& v0, const DVec3& v1, const DVec3& v2, const DVec3& normal)
{
    constexpr double h = 0.5;
    const DVec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
    const DVec3 v[3] = {v0, v1, v2};
    // Nine axes: box axis x triangle edge.
    for (int i = 0; i < 3; ++i) {
        const DVec3& ed = e[i];
        // axis = (1,0,0) x ed = (0, -ed.z, ed.y)
        {
            const double p0 = -ed.z * v[0].y + ed.y * v[0].z, p1 = -ed.z * v[1].y + ed.y * v[1].z,
                         p2 = -ed.z * v[2].y + ed.y * v[2].z;
            const double r = h * (std::abs(ed.z) + std::abs(ed.y));
            if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
        }
        // axis = (0,1,0) x ed = (ed.z, 0, -ed.x)
        {
            const double p0 = ed.z * v[0].x - ed.x * v[0].z, p1 = ed.z * v[1].x - ed.x * v[1].z,
                         p2 = ed.z * v[2].x - ed.x * v[2].z;
            const double r = h * (std::abs(ed.z) + std::abs(ed.x));
            if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
        }
        // axis = (0,0,1) x ed = (-ed.y, ed.x, 0)
        {
            const double p0 = -ed.y * v[0].x + ed.x * v[0].y, p1 = -ed.y * v[1].x + ed.x * v[1].y,
                         p2 = -ed.y * v[2].x + ed.x * v[2].y;
            const double r = h * (std::abs(ed.y) + std::abs(ed.x));
            if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
        }
    }
    // The triangle's plane against the box.
    const double d = glm::dot(normal, v0);
    const double r = h * (std::abs(normal.x) + std::abs(normal.y) + std::abs(normal.z));
    return std::abs(d) <= r;
    // (The three box axes are the candidate range itself.)
}

/// Separating-axis test of a 2D triangle against the diamond |u| + |v| <= 0.5
/// centred at the origin (axes: the triangle's edge normals and the diamond's).
bool triangleTouchesDiamond(const double (&u)[3], const double (&v)[3])
{
    constexpr double h = 0.5;
    for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        const double nu = -(v[j] - v[i]), nv = u[j] - u[i]; // an edge normal (either sign works for SAT)
        if (nu == 0.0 && nv == 0.0) continue;
        const double p0 = nu * u[0] + nv * v[0], p1 = nu * u[1] + nv * v[1], p2 = nu * u[2] + nv * v[2];
        const double r = h * std::max(std::abs(nu), std::abs(nv)); // the diamond's support along (nu, nv)
        if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
    for (const double s : {1.0, -1.0}) { // the diamond's own edge normals (1, 1) and (1, -1)
        const double p0 = u[0] + s * v[0], p1 = u[1] + s * v[1], p2 = u[2] + s * v[2];
        if (std::min({p0, p1, p2}) > h || std::max({p0, p1, p2}) < -h) return false;
    }
    return true;
}

/// The thin 6-separating test (Schwarz & Seidel 2010), vertices relative to
/// the voxel centre.
bool triangleTouchesVoxelThin(const DVec3& v0, const DVec3& v1, const DVec3& v2, const DVec3& normal)
{
    const double dominant = std::max({std::abs(normal.x), std::abs(normal.y), std::abs(normal.z)});
    if (std::abs(glm::dot(normal, v0)) > 0.5 * dominant) return false;
    const double xs[3] = {v0.x, v1.x, v2.x}, ys[3] = {v0.y, v1.y, v2.y}, zs[3] = {v0.z, v1.z, v2.z};
    return triangleTouchesDiamond(xs, ys) && triangleTouchesDiamond(ys, zs) && triangleTouchesDiamond(zs, xs);
}

/// Barycentric coordinates of the point of triangle (a,b,c) nearest p (Ericson, RTCD 5.1.5).
DVec3 closestBarycentric(const DVec3& p, const DVec3& a, const DVec3& b, const DVec3& c)
{
    const DVec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
    const DVec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double v = d1 / (d1 - d3);
        return {1 - v, v, 0};
    }
    const DVec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double w = d2 / (d2 - d6);
        return {1 - w, 0, w};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return {0, 1 - w, w};
    }
    const double denom = 1.0 / (va + vb + vc);
    const double v = vb * denom, w = vc * denom;
    return {1 - v - w, v, w};
}

struct Hit {
    uint64_t key;      ///< packed coordinate (x major), for sorting
    uint32_t triangle; ///< lowest triangle index wins a voxel
    uint32_t colour;
};

uint64_t packCoord(int32_t x, int32_t y, int32_t z)
{
    return (uint64_t(uint32_t(x)) << 42) | (uint64_t(uint32_t(y)) << 21) | uint64_t(uint32_t(z));
}

} // namespace

std::vector<VoxelRecord> voxelizeSurface(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats,
                                         int threads, SurfaceMode mode)
{
    const Stopwatch sw;
    const Transform& xform = placement.xform;
    const CoordBBox& ext = placement.extent;
    VDBVOX_CHECK(ext.min == Coord(0, 0, 0), "internal: voxelizer grids start at the origin");
    const size_t nTri = mesh.triangles.size();
    const bool vertexColours = mesh.vertexColours.size() == mesh.positions.size() && !mesh.vertexColours.empty();

    // Triangles in fixed chunks: each chunk's hits in one vector, concatenated
    // in chunk order, so scheduling cannot change the result.
    constexpr size_t kChunk = 2048;
    const size_t chunks = (nTri + kChunk - 1) / kChunk;
    std::vector<std::vector<Hit>> chunkHits(chunks);
    std::vector<uint64_t> chunkTests(chunks, 0), chunkZero(chunks, 0);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    Progress progress("voxelizing", chunks);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), chunks, [&](size_t ci) {
            progress.advance();
            auto& hits = chunkHits[ci];
            const size_t t0 = ci * kChunk, t1 = std::min(nTri, t0 + kChunk);
            for (size_t t = t0; t < t1; ++t) {
                const auto& tri = mesh.triangles[t];
                const DVec3 a = xform.worldToIndex(mesh.positions[tri[0]]);
                const DVec3 b = xform.worldToIndex(mesh.positions[tri[1]]);
                const DVec3 c = xform.worldToIndex(mesh.positions[tri[2]]);
                const DVec3 normal = glm::cross(b - a, c - a);
                if (glm::dot(normal, normal) == 0.0) {
                    ++chunkZero[ci];
                    continue;
                }
                const DVec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
                int32_t imin[3], imax[3];
                for (int k = 0; k < 3; ++k) {
                    // Closed voxel cubes [i, i+1] touching [lo, hi].
                    imin[k] = std::max<int32_t>(ext.min[k], int32_t(std::ceil(lo[k])) - 1);
                    imax[k] = std::min<int32_t>(ext.max[k], int32_t(std::floor(hi[k])));
                }
                const int32_t material = t < mesh.triangleMaterial.size() ? mesh.triangleMaterial[t] : -1; // may be empty
                const uint32_t flat = material >= 0 ? mesh.materials[size_t(material)].diffuse.packed()
                                                    : kDefaultMeshColour.packed();
                // A textured material with texture coordinates on this triangle:
                // each voxel takes the texel at the surface point nearest its centre.
                const Texture* texture = material >= 0 ? mesh.materials[size_t(material)].texture.get() : nullptr;
                const std::array<uint32_t, 3>* uv =
                    texture && t < mesh.triangleTexcoords.size() && mesh.triangleTexcoords[t][0] != kNoTexcoord
                        ? &mesh.triangleTexcoords[t]
                        : nullptr;
                const float materialAlpha = material >= 0 ? mesh.materials[size_t(material)].diffuse.af() : 1.0f;
                for (int32_t x = imin[0]; x <= imax[0]; ++x)
                    for (int32_t y = imin[1]; y <= imax[1]; ++y)
                        for (int32_t z = imin[2]; z <= imax[2]; ++z) {
                            ++chunkTests[ci];
                            const DVec3 centre(x + 0.5, y + 0.5, z + 0.5);
                            const bool touches = mode == SurfaceMode::Thin
                                                     ? triangleTouchesVoxelThin(a - centre, b - centre, c - centre, normal)
                                                     : triangleTouchesBox(a - centre, b - centre, c - centre, normal);
                            if (!touches) continue;
                            uint32_t colour = flat;
                            if (uv) {
                                const DVec3 w = closestBarycentric(centre, a, b, c);
                                const glm::vec2 &uv0 = mesh.texcoords[(*uv)[0]], &uv1 = mesh.texcoords[(*uv)[1]],
                                                &uv2 = mesh.texcoords[(*uv)[2]];
                                const Rgba8 texel = texture->sample(w.x * uv0.x + w.y * uv1.x + w.z * uv2.x,
                                                                    w.x * uv0.y + w.y * uv1.y + w.z * uv2.y);
                                colour = Rgba8::fromFloat(texel.rf(), texel.gf(), texel.bf(), texel.af() * materialAlpha).packed();
                                if ((colour & 0xffu) == 0) colour |= 1u; // a transparent texel still marks the surface
                            } else if (material < 0 && vertexColours) {
                                const DVec3 w = closestBarycentric(centre, a, b, c);
                                const Rgba8 ca = mesh.vertexColours[tri[0]], cb = mesh.vertexColours[tri[1]],
                                            cc = mesh.vertexColours[tri[2]];
                                colour = Rgba8::fromFloat(float(w.x * ca.rf() + w.y * cb.rf() + w.z * cc.rf()),
                                                          float(w.x * ca.gf() + w.y * cb.gf() + w.z * cc.gf()),
                                                          float(w.x * ca.bf() + w.y * cb.bf() + w.z * cc.bf()),
                                                          float(w.x * ca.af() + w.y * cb.af() + w.z * cc.af()))
                                             .packed();
                                if ((colour & 0xffu) == 0) colour |= 1u;
                            }
                            hits.push_back({packCoord(x, y, z), uint32_t(t), colour});
                        }
            }
        });
    });
    progress.finish();
    size_t total = 0;
    for (const auto& h : chunkHits) total += h.size();
    std::vector<Hit> all;
    all.reserve(total);
    for (auto& h : chunkHits) {
        all.insert(all.end(), h.begin(), h.end());
        std::vector<Hit>().swap(h);
    }
    arena.execute([&] {
        tbb::parallel_sort(all.begin(), all.end(), [](const Hit& p, const Hit& q) {
            return p.key != q.key ? p.key < q.key : p.triangle < q.triangle;
        });
    });
    std::vector<VoxelRecord> out;
    out.reserve(all.size());
    for (size_t i = 0; i < all.size(); ++i) {
        if (i > 0 && all[i].key == all[i - 1].key) continue; // lowest triangle index kept
        const uint64_t k = all[i].key;
        out.push_back({Coord(int32_t(k >> 42), int32_t((k >> 21) & 0x1fffff), int32_t(k & 0x1fffff)), Rgba8(all[i].colour)});
    }
    if (stats) {
        stats->triangles = nTri;
        stats->zeroAreaTriangles = 0;
        stats->candidateTests = 0;
        for (size_t ci = 0; ci < chunks; ++ci) {
            stats->zeroAreaTriangles += chunkZero[ci];
            stats->candidateTests += chunkTests[ci];
        }
        stats->voxels = out.size();
        stats->milliseconds = sw.milliseconds();
    }
    return out;
}

} // namespace vdbvox
