// voxelizer.cpp — conservative and thin surface voxelization (host, TBB).
#include "vdbvox/mesh/voxelizer.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/base/radix_sort.h"
#include "vdbvox/base/stopwatch.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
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
    if (mesh.isPointCloud())
        VDBVOX_CHECK(longest > 0.0 && std::isfinite(longest), "the point cloud has no extent (its ",
                     mesh.positions.size(), mesh.positions.size() == 1 ? " point is" : " points are",
                     " at one position), so it fits no grid");
    VDBVOX_CHECK(longest > 0.0 && std::isfinite(longest),
                 "the mesh has no extent (every triangle is degenerate or all vertices coincide)");
    // The surface keeps this clearance from the padding on every side: a face
    // exactly on a voxel boundary would otherwise mark the padding voxel
    // beyond it too (the conservative test takes closed boxes).
    constexpr double kClearance = 1.0 / 1024.0;
    double vs = voxelSize;
    if (!(vs > 0.0)) {
        VDBVOX_CHECK(resolution >= 1 && resolution <= (1 << 20), "resolution must be 1..", 1 << 20, ", got ",
                     resolution);
        const int inside = resolution - 2 * padding;
        VDBVOX_CHECK(inside >= 1, "a grid of ", resolution, " voxels leaves none for the mesh inside a padding of ",
                     padding, " on each side");
        // `resolution` voxels along the longest axis, padding included.
        vs = longest / (double(inside) - 2.0 * kClearance);
    }
    GridPlacement p;
    int64_t dims[3];
    for (int a = 0; a < 3; ++a) {
        const double span = size[a] / vs + 2.0 * kClearance;
        VDBVOX_CHECK(std::isfinite(span) && span <= double(int64_t(1) << 20), "the grid would need ", span,
                     " voxels along an axis (limit ", 1 << 20, "): use a larger --voxel-size or a lower --res");
        dims[a] = std::max<int64_t>(1, int64_t(std::ceil(span - 1e-9))) + 2 * padding;
        VDBVOX_CHECK(dims[a] <= (int64_t(1) << 20), "the grid would need ", dims[a], " voxels along an axis (limit ",
                     1 << 20, "): use a larger --voxel-size or a lower --res");
    }
    // Centre the mesh in its grid, with `padding` voxels on each side.
    const DVec3 gridSize = DVec3(double(dims[0]), double(dims[1]), double(dims[2])) * vs;
    const DVec3 origin = (lo + hi) * 0.5 - gridSize * 0.5;
    p.xform = Transform(vs, origin);
    p.extent = CoordBBox::fromDim(int32_t(dims[0]), int32_t(dims[1]), int32_t(dims[2]));
    return p;
}

namespace {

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

/// The conservative (26-separating) triangle/voxel test with everything that
/// depends only on the triangle computed once (Schwarz & Seidel 2010): voxel
/// [p, p+1] overlaps the triangle iff it overlaps the triangle's plane and,
/// in each of the three axis-aligned projections, lies on the inner side of
/// every projected edge (the box's bounding-box test is the candidate range).
/// These are the box/triangle separating axes (Akenine-Möller 2001) other than
/// the box's own — the plane normal and the nine edge x axis products — each
/// tested on the side that can separate; per voxel it costs one dot product
/// for the plane and two multiply-adds per edge.
class TriangleBoxTest {
public:
    TriangleBoxTest(const DVec3& a, const DVec3& b, const DVec3& c, const DVec3& normal) : mNormal(normal)
    {
        // Plane: the box corners extreme along the normal, relative to a.
        const DVec3 critical(normal.x > 0.0 ? 1.0 : 0.0, normal.y > 0.0 ? 1.0 : 0.0, normal.z > 0.0 ? 1.0 : 0.0);
        mPlaneNear = glm::dot(normal, critical - a);
        mPlaneFar = glm::dot(normal, (DVec3(1.0) - critical) - a);
        const DVec3 v[3] = {a, b, c};
        // Projection k drops axis k: (y,z) for k=0, (z,x) for 1, (x,y) for 2.
        for (int k = 0; k < 3; ++k) {
            const int u = (k + 1) % 3, w = (k + 2) % 3;
            const double orientation = normal[k] < 0.0 ? -1.0 : 1.0;
            for (int i = 0; i < 3; ++i) {
                const DVec3 e = v[(i + 1) % 3] - v[i];
                Edge& ed = mEdges[k][i];
                ed.nu = -e[w] * orientation; // the projected edge's inner normal
                ed.nw = e[u] * orientation;
                ed.d = -(ed.nu * v[i][u] + ed.nw * v[i][w]) + std::max(0.0, ed.nu) + std::max(0.0, ed.nw);
            }
        }
    }

    bool touches(int32_t x, int32_t y, int32_t z) const
    {
        const DVec3 p(x, y, z);
        const double np = glm::dot(mNormal, p);
        if ((np + mPlaneNear) * (np + mPlaneFar) > 0.0) return false;
        for (int k = 0; k < 3; ++k) {
            const int u = (k + 1) % 3, w = (k + 2) % 3;
            for (const Edge& ed : mEdges[k])
                if (ed.nu * p[u] + ed.nw * p[w] + ed.d < 0.0) return false;
        }
        return true;
    }

private:
    struct Edge {
        double nu, nw, d;
    };
    DVec3 mNormal;
    double mPlaneNear, mPlaneFar;
    Edge mEdges[3][3];
};

/// The colour triangle t gives voxel `coord` (see voxelizeSurface).
template <class Corners>
uint32_t surfaceColour(const Mesh& mesh, size_t t, const Coord& coord, bool vertexColours, const Corners& corners)
{
    const int32_t material = t < mesh.triangleMaterial.size() ? mesh.triangleMaterial[t] : -1; // may be empty
    const uint32_t flat =
        material >= 0 ? mesh.materials[size_t(material)].diffuse.packed() : kDefaultMeshColour.packed();
    // A textured material with texture coordinates on this triangle.
    const Texture* texture = material >= 0 ? mesh.materials[size_t(material)].texture.get() : nullptr;
    const std::array<uint32_t, 3>* uv =
        texture && t < mesh.triangleTexcoords.size() && mesh.triangleTexcoords[t][0] != kNoTexcoord
            ? &mesh.triangleTexcoords[t]
            : nullptr;
    if (!uv && !(material < 0 && vertexColours)) return flat;
    DVec3 a, b, c;
    corners(t, a, b, c);
    const DVec3 w = closestBarycentric(DVec3(coord.x + 0.5, coord.y + 0.5, coord.z + 0.5), a, b, c);
    uint32_t colour;
    if (uv) {
        const float materialAlpha = mesh.materials[size_t(material)].diffuse.af();
        const glm::vec2 &uv0 = mesh.texcoords[(*uv)[0]], &uv1 = mesh.texcoords[(*uv)[1]],
                        &uv2 = mesh.texcoords[(*uv)[2]];
        const Rgba8 texel =
            texture->sample(w.x * uv0.x + w.y * uv1.x + w.z * uv2.x, w.x * uv0.y + w.y * uv1.y + w.z * uv2.y);
        colour = Rgba8::fromFloat(texel.rf(), texel.gf(), texel.bf(), texel.af() * materialAlpha).packed();
    } else {
        const auto& tri = mesh.triangles[t];
        const Rgba8 ca = mesh.vertexColours[tri[0]], cb = mesh.vertexColours[tri[1]], cc = mesh.vertexColours[tri[2]];
        colour = Rgba8::fromFloat(float(w.x * ca.rf() + w.y * cb.rf() + w.z * cc.rf()),
                                  float(w.x * ca.gf() + w.y * cb.gf() + w.z * cc.gf()),
                                  float(w.x * ca.bf() + w.y * cb.bf() + w.z * cc.bf()),
                                  float(w.x * ca.af() + w.y * cb.af() + w.z * cc.af()))
                     .packed();
    }
    if ((colour & 0xffu) == 0) colour |= 1u; // a transparent texel still marks the surface
    return colour;
}

} // namespace

namespace {

/// The candidate voxels of a triangle in index space: those whose closed
/// cubes [i, i+1] touch its box [lo, hi], clipped to `ext`.  False when none
/// is left.  The voxelizer tests these; SurfaceChunks bins by them, so the
/// two must agree.
bool candidateVoxels(const DVec3& lo, const DVec3& hi, const CoordBBox& ext, int32_t imin[3], int32_t imax[3])
{
    bool any = true;
    for (int k = 0; k < 3; ++k) {
        imin[k] = std::max<int32_t>(ext.min[k], int32_t(std::ceil(lo[k])) - 1);
        imax[k] = std::min<int32_t>(ext.max[k], int32_t(std::floor(hi[k])));
        any = any && imin[k] <= imax[k];
    }
    return any;
}

/// Triangle t's corners in index space.
void triangleCorners(const Mesh& mesh, const Transform& xform, size_t t, DVec3& a, DVec3& b, DVec3& c)
{
    const auto& tri = mesh.triangles[t];
    a = xform.worldToIndex(mesh.positions[tri[0]]);
    b = xform.worldToIndex(mesh.positions[tri[1]]);
    c = xform.worldToIndex(mesh.positions[tri[2]]);
}

/// The voxels triangle t may touch (candidateVoxels of its index-space box),
/// with its corners and normal (b - a) x (c - a): false for a triangle with
/// no area at this voxel size (counted in `zeroArea`) or none left in `ext`.
/// The voxelizer tests and SurfaceChunks bins by this one rule.
bool triangleCandidates(const Mesh& mesh, const Transform& xform, size_t t, const CoordBBox& ext, DVec3& a, DVec3& b,
                        DVec3& c, DVec3& normal, int32_t imin[3], int32_t imax[3], uint64_t& zeroArea)
{
    triangleCorners(mesh, xform, t, a, b, c);
    normal = glm::cross(b - a, c - a);
    if (glm::dot(normal, normal) == 0.0) {
        ++zeroArea;
        return false;
    }
    const DVec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    return candidateVoxels(lo, hi, ext, imin, imax);
}

/// The part of triangle (a, b, c) inside the cube [corner, corner + 1]
/// (Sutherland-Hodgman against its six faces): at most 9 corners in `poly`,
/// their count returned (0: it only touched the cube within rounding).  A
/// face no corner lies beyond keeps the polygon as it is, so it is skipped —
/// a triangle of a few voxels crosses two or three of a voxel's six faces —
/// and the corners pass between two buffers rather than being copied back
/// (the copies were a tenth of a --store-normals conversion).
int clipTriangleToCube(const DVec3& a, const DVec3& b, const DVec3& c, const DVec3& corner, DVec3 poly[12])
{
    DVec3 other[12];
    DVec3* cur = poly;
    DVec3* next = other;
    cur[0] = a;
    cur[1] = b;
    cur[2] = c;
    int count = 3;
    for (int axis = 0; axis < 3 && count > 0; ++axis)
        for (int side = 0; side < 2 && count > 0; ++side) {
            // Keep sign * (x[axis] - plane) <= 0.
            const double plane = corner[axis] + side, sign = side ? 1.0 : -1.0;
            bool beyond = false;
            for (int i = 0; i < count && !beyond; ++i) beyond = sign * (cur[i][axis] - plane) > 0.0;
            if (!beyond) continue;
            int m = 0;
            for (int i = 0; i < count; ++i) {
                const DVec3& p = cur[i];
                const DVec3& q = cur[i + 1 < count ? i + 1 : 0];
                const double dp = sign * (p[axis] - plane), dq = sign * (q[axis] - plane);
                if (dp <= 0.0) next[m++] = p;
                if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) {
                    DVec3 x = p + (q - p) * (dp / (dp - dq));
                    x[axis] = plane; // exactly on the face
                    next[m++] = x;
                }
            }
            count = m;
            std::swap(cur, next);
        }
    if (cur != poly) std::copy(cur, cur + count, poly);
    return count;
}

/// Twice the vector area of a planar polygon (its normal times twice its area).
DVec3 polygonAreaVector(const DVec3* poly, int count)
{
    DVec3 sum(0.0);
    for (int i = 1; i + 1 < count; ++i) sum += glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]);
    return sum;
}

} // namespace

VoxelRecords voxelizeSurface(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats, int threads,
                             SurfaceMode mode, std::vector<NormalRecord>* normals)
{
    return voxelizeSurfaceOf(mesh, nullptr, placement, stats, threads, mode, normals);
}

VoxelRecords voxelizeSurfaceOf(const Mesh& mesh, const std::vector<uint32_t>* subset, const GridPlacement& placement,
                               VoxelizeStats* stats, int threads, SurfaceMode mode, std::vector<NormalRecord>* normals)
{
    const Stopwatch sw;
    const Transform& xform = placement.xform;
    const CoordBBox& ext = placement.extent;
    // A grid starts at the origin; a part of one (a streamed voxelization)
    // may start further in.  Keys are relative to the part's corner.
    VDBVOX_CHECK(ext.min.x >= 0 && ext.min.y >= 0 && ext.min.z >= 0,
                 "internal: voxelizer grids start at the origin (parts of them beyond it)");
    const int32_t x0 = ext.min.x, y0 = ext.min.y, z0 = ext.min.z;
    // The triangles to voxelize: all, or the caller's subset (ascending, so
    // the lowest index still wins a voxel).
    const size_t nTri = mesh.triangles.size();
    const size_t nWork = subset ? subset->size() : nTri;
    const bool vertexColours = mesh.vertexColours.size() == mesh.positions.size() && !mesh.vertexColours.empty();

    // A hit is one 8-byte word: the voxel's coordinates (bit fields, x major:
    // the x-major order of the output) above the triangle's index.  Colours
    // are worked out after de-duplication, for the surviving hits only.
    auto bitsFor = [](uint64_t n) {
        int b = 1;
        while ((uint64_t(1) << b) < n) ++b;
        return b;
    };
    const int yBits = bitsFor(uint64_t(ext.dim(1))), zBits = bitsFor(uint64_t(ext.dim(2)));
    const int keyBits = bitsFor(uint64_t(ext.dim(0))) + yBits + zBits, triangleBits = bitsFor(nTri);
    VDBVOX_CHECK(keyBits + triangleBits <= 64, "a grid of ", ext.dim(0), "x", ext.dim(1), "x", ext.dim(2),
                 " voxels with ", nTri,
                 " triangles is beyond the voxelizer's 64-bit hit keys; use a coarser --res or --voxel-size");
    const uint64_t triangleMask = (uint64_t(1) << triangleBits) - 1;

    // Index-space vertices of triangle t.
    auto corners = [&](size_t t, DVec3& a, DVec3& b, DVec3& c) { triangleCorners(mesh, xform, t, a, b, c); };

    // Triangles in chunks: each chunk's hits in one vector, concatenated in
    // chunk order, so neither scheduling nor the chunk size can change the
    // result — the hits arrive in ascending triangle order, which the stable
    // sort keeps.  At least ~64 chunks however few the triangles: a streamed
    // part of a fine grid gets a few thousand triangles, each covering many
    // voxels, and one chunk would run them all on one thread.
    const size_t kChunk = std::clamp<size_t>(nWork / 64, 1, 2048);
    const size_t chunks = (nWork + kChunk - 1) / kChunk;
    std::vector<std::vector<uint64_t>> chunkHits(chunks);
    std::vector<uint64_t> chunkTests(chunks, 0), chunkZero(chunks, 0);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    Progress progress("voxelizing", chunks);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), chunks, [&](size_t ci) {
            progress.advance();
            auto& hits = chunkHits[ci];
            const size_t i0 = ci * kChunk, i1 = std::min(nWork, i0 + kChunk);
            hits.reserve(4 * (i1 - i0));
            // Counted locally: neighbouring chunks' counters share a cache line.
            uint64_t tests = 0, zeroArea = 0;
            for (size_t i = i0; i < i1; ++i) {
                const size_t t = subset ? (*subset)[i] : i;
                DVec3 a, b, c, normal;
                int32_t imin[3], imax[3];
                if (!triangleCandidates(mesh, xform, t, ext, a, b, c, normal, imin, imax, zeroArea)) continue;
                const TriangleBoxTest box(a, b, c, normal);
                for (int32_t x = imin[0]; x <= imax[0]; ++x)
                    for (int32_t y = imin[1]; y <= imax[1]; ++y)
                        for (int32_t z = imin[2]; z <= imax[2]; ++z) {
                            ++tests;
                            bool touches;
                            if (mode == SurfaceMode::Thin) {
                                const DVec3 centre(x + 0.5, y + 0.5, z + 0.5);
                                touches = triangleTouchesVoxelThin(a - centre, b - centre, c - centre, normal);
                            } else {
                                touches = box.touches(x, y, z);
                            }
                            if (!touches) continue;
                            const uint64_t voxel =
                                (uint64_t(x - x0) << (yBits + zBits)) | (uint64_t(y - y0) << zBits) | uint64_t(z - z0);
                            hits.push_back((voxel << triangleBits) | uint64_t(t));
                        }
            }
            chunkTests[ci] = tests;
            chunkZero[ci] = zeroArea;
        });
    });
    progress.finish();
    std::vector<size_t> chunkStart(chunks + 1, 0);
    for (size_t ci = 0; ci < chunks; ++ci) chunkStart[ci + 1] = chunkStart[ci] + chunkHits[ci].size();
    UninitializedVector<uint64_t> all(chunkStart[chunks]); // written at once by the parallel copy below
    VoxelRecords out;
    arena.execute([&] {
        tbb::parallel_for(size_t(0), chunks, [&](size_t ci) {
            std::copy(chunkHits[ci].begin(), chunkHits[ci].end(), all.begin() + std::ptrdiff_t(chunkStart[ci]));
            std::vector<uint64_t>().swap(chunkHits[ci]);
        });
        // By voxel, stably: the first hit of each voxel is its lowest triangle.
        stableRadixSort(all, [triangleBits](uint64_t w) { return w >> triangleBits; });
        // One record per voxel, in blocks: count each block's first hits,
        // then write them at the block's offset — with the winning
        // triangle's colour: its texture at the surface point nearest the
        // voxel centre, else its material's Kd, else its vertex colours there.
        auto firstOfVoxel = [&](size_t i) {
            return i == 0 || (all[i] >> triangleBits) != (all[i - 1] >> triangleBits);
        };
        constexpr size_t kBlock = size_t(1) << 16;
        const size_t blocks = (all.size() + kBlock - 1) / kBlock;
        std::vector<size_t> blockStart(blocks + 1, 0);
        tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
            size_t n = 0;
            for (size_t i = b * kBlock, e = std::min(all.size(), i + kBlock); i < e; ++i) n += firstOfVoxel(i) ? 1 : 0;
            blockStart[b + 1] = n;
        });
        for (size_t b = 0; b < blocks; ++b) blockStart[b + 1] += blockStart[b];
        out.resize(blockStart[blocks]);
        // Stored normals: one slot per record; a voxel whose triangles cancel
        // out is marked and dropped below.
        std::vector<NormalRecord> normalSlots(normals ? out.size() : 0);
        std::vector<uint8_t> hasNormal(normals ? out.size() : 0, 0);
        const uint64_t yMask = (uint64_t(1) << yBits) - 1, zMask = (uint64_t(1) << zBits) - 1;
        tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
            std::vector<DVec3> pieces; // a voxel's triangles clipped to it (stored normals)
            size_t o = blockStart[b];
            for (size_t i = b * kBlock, e = std::min(all.size(), i + kBlock); i < e; ++i) {
                if (!firstOfVoxel(i)) continue;
                const uint64_t voxel = all[i] >> triangleBits;
                const Coord coord(x0 + int32_t(voxel >> (yBits + zBits)), y0 + int32_t((voxel >> zBits) & yMask),
                                  z0 + int32_t(voxel & zMask));
                if (normals) {
                    // Every hit of this voxel follows: the sum of the triangles' cross
                    // products is their area-weighted normal (index space is a uniform
                    // scale of world space, so the direction is the world's).
                    // The normal weighs each triangle by its area inside the
                    // cube (the whole triangle's where all of them merely touch
                    // it); the contour is the slab, along the code's
                    // octahedron point, that holds those pieces.
                    const DVec3 corner(coord.x, coord.y, coord.z);
                    DVec3 inside(0.0), whole(0.0);
                    // Each triangle's piece once, kept for the contour below.
                    pieces.clear();
                    size_t end = i;
                    for (; end < all.size() && (all[end] >> triangleBits) == voxel; ++end) {
                        DVec3 p0, p1, p2; // (b is the block index here)
                        corners(size_t(all[end] & triangleMask), p0, p1, p2);
                        whole += glm::cross(p1 - p0, p2 - p0);
                        DVec3 poly[12];
                        const int k = clipTriangleToCube(p0, p1, p2, corner, poly);
                        inside += polygonAreaVector(poly, k);
                        pieces.insert(pieces.end(), poly, poly + k);
                    }
                    const DVec3 sum = glm::length(inside) > 1e-9 * glm::length(whole) ? inside : whole;
                    const double len = glm::length(sum);
                    if (len > 0.0 && std::isfinite(len)) {
                        const uint16_t code = encodeOctahedral(Vec3(sum / len));
                        const DVec3 n(octahedronPoint(code)); // the contour's measure
                        const DVec3 centre = corner + DVec3(0.5);
                        double lo = 0.0, hi = 0.0;
                        bool any = false;
                        for (const DVec3& q : pieces) {
                            const double d = glm::dot(n, q - centre);
                            lo = any ? std::min(lo, d) : d;
                            hi = any ? std::max(hi, d) : d;
                            any = true;
                        }
                        normalSlots[o] = {coord, code, any ? encodeContour(lo, hi) : kNoContour};
                        hasNormal[o] = 1;
                    }
                }
                out[o++] = {coord,
                            Rgba8(surfaceColour(mesh, size_t(all[i] & triangleMask), coord, vertexColours, corners))};
            }
        });
        if (normals) {
            normals->clear();
            normals->reserve(normalSlots.size());
            for (size_t k = 0; k < normalSlots.size(); ++k)
                if (hasNormal[k]) normals->push_back(normalSlots[k]);
        }
    });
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

uint64_t voxelizeSurfaceInto(Volume& volume, const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats,
                             int threads, SurfaceMode mode, std::vector<NormalRecord>* normals, uint64_t slabVoxels)
{
    const Stopwatch sw;
    const CoordBBox& ext = placement.extent;
    // A surface crosses each column about twice: its voxels are about twice
    // the grid's largest face.  Slabs are at least one voxel thick.
    const double faces = std::max({double(ext.dim(0)) * double(ext.dim(1)), double(ext.dim(1)) * double(ext.dim(2)),
                                   double(ext.dim(0)) * double(ext.dim(2))});
    const double perSlice = std::max(1.0, 2.0 * faces / double(std::max<int64_t>(1, ext.dim(0))));
    const int32_t width = int32_t(std::clamp(double(slabVoxels) / perSlice, 1.0, double(ext.dim(0))));
    uint64_t inserted = 0;
    VoxelizeStats total;
    std::vector<NormalRecord> slabNormals;
    for (int32_t x = ext.min.x; x <= ext.max.x; x += width) {
        GridPlacement slab = placement;
        slab.extent.min.x = x;
        slab.extent.max.x = std::min(ext.max.x, x + width - 1);
        VoxelizeStats s;
        const VoxelRecords voxels = voxelizeSurface(mesh, slab, &s, threads, mode, normals ? &slabNormals : nullptr);
        volume.insertBatch(voxels.data(), voxels.size());
        inserted += voxels.size();
        if (normals) normals->insert(normals->end(), slabNormals.begin(), slabNormals.end());
        total.triangles = s.triangles;
        total.zeroAreaTriangles = s.zeroAreaTriangles; // the same in every slab: a triangle's area, not its place
        total.candidateTests += s.candidateTests;
        total.voxels += s.voxels;
    }
    if (stats) {
        *stats = total;
        stats->milliseconds = sw.milliseconds();
    }
    return inserted;
}

SurfaceChunks::SurfaceChunks(const Mesh& mesh, const GridPlacement& placement, int64_t edge)
    : mMesh(mesh), mPlacement(placement), mEdge(std::max<int64_t>(1, edge))
{
    const CoordBBox& ext = placement.extent;
    VDBVOX_CHECK(ext.min == Coord(0, 0, 0), "internal: chunked grids start at the origin");
    for (int a = 0; a < 3; ++a) mPerAxis[a] = (ext.dim(a) + mEdge - 1) / mEdge;
    mBins.resize(size_t(mPerAxis[0] * mPerAxis[1] * mPerAxis[2]));
    const Transform& xform = placement.xform;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        // The voxelizer's candidate voxels, then the cubes those voxels lie in.
        DVec3 a, b, c, normal;
        int32_t imin[3], imax[3];
        if (!triangleCandidates(mesh, xform, t, ext, a, b, c, normal, imin, imax, mZeroArea)) continue;
        int64_t c0[3], c1[3];
        for (int k = 0; k < 3; ++k) {
            c0[k] = imin[k] / mEdge;
            c1[k] = imax[k] / mEdge;
        }
        for (int64_t x = c0[0]; x <= c1[0]; ++x)
            for (int64_t y = c0[1]; y <= c1[1]; ++y)
                for (int64_t z = c0[2]; z <= c1[2]; ++z)
                    mBins[size_t((x * mPerAxis[1] + y) * mPerAxis[2] + z)].push_back(uint32_t(t));
    }
}

VoxelRecords SurfaceChunks::voxelize(const CoordBBox& box, int threads, SurfaceMode mode, VoxelizeStats* stats,
                                     std::vector<NormalRecord>* normals) const
{
    const int64_t cx = box.min.x / mEdge, cy = box.min.y / mEdge, cz = box.min.z / mEdge;
    VDBVOX_CHECK(cx < mPerAxis[0] && cy < mPerAxis[1] && cz < mPerAxis[2] && box.max.x / mEdge == cx &&
                     box.max.y / mEdge == cy && box.max.z / mEdge == cz,
                 "internal: a chunk box that is not inside one cube of the bins");
    const std::vector<uint32_t>& triangles = mBins[size_t((cx * mPerAxis[1] + cy) * mPerAxis[2] + cz)];
    if (triangles.empty()) return {};
    GridPlacement part = mPlacement;
    part.extent = box;
    return voxelizeSurfaceOf(mMesh, &triangles, part, stats, threads, mode, normals);
}

} // namespace vdbvox
