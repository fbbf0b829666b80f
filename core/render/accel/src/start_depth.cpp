// start_depth.cpp — splatting the skip grid's occupied cubes into the coarse
// start-depth buffer (host).
#include "vdbvox/render/accel/start_depth.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace vdbvox {

namespace {

/// A grown box's footprint: the blocks its projection may touch and the
/// nearest distance from the eye to it.
struct Footprint {
    int32_t bx0, by0, bx1, by1; ///< inclusive block range
    float depth;
    float far; ///< farthest distance from the eye to the grown box
};

/// Points to continuous pixel coordinates (base/ray_generator.h).
using Projector = PixelProjection<double>;

using Float4 = float __attribute__((vector_size(16)));
using Int4 = int32_t __attribute__((vector_size(16)));

/// Projector's map written as two ratios of linear functions of the point
/// relative to the eye: x = (r . u) / (r . n) - cx, y = (r . v) / (r . n) -
/// cy.  Linear terms split by axis, so a box's corners project by sums of
/// per-face terms (CubeFromEye); the figures round differently from
/// Projector's in the last bits of a double, far below the footprints'
/// eighth of a pixel.
struct ProjectionTerms {
    DVec3 u, v, n;
    double cx, cy;
    explicit ProjectionTerms(const Projector& p)
    {
        u = (p.g11 * p.du - p.g01 * p.dv) * p.invDet;
        v = (p.g00 * p.dv - p.g01 * p.du) * p.invDet;
        n = p.normal * p.invCornerDotNormal;
        cx = glm::dot(p.corner, u) + 0.5;
        cy = glm::dot(p.corner, v) + 0.5;
    }
};

/// A box of a cube's voxels (cube-relative, inclusive) and the squared
/// distance from the eye to the nearest of its voxels grown (a lower bound:
/// the distance to the grown box itself, which is the nearest voxel's where
/// the box is full).
struct PartBox {
    int32_t lo[3], hi[3];
    double near2;
    /// The smallest box holding this one and `o`, at the nearer of the two.
    void merge(const PartBox& o)
    {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], o.lo[a]);
            hi[a] = std::max(hi[a], o.hi[a]);
        }
        near2 = std::min(near2, o.near2);
    }
};

/// One cube's slabs along one axis as the eye sees them: the faces of its
/// grown cells (cell k's low face corner + k s - grow, its high face corner
/// + (k + 1) s + grow, for cells of s voxels: single voxels, or the whole
/// cube as cell 0), their offsets from the eye, their terms of the
/// projection, and the cells' squared gaps from the eye.  They depend on the
/// cube's index along the axis alone, so a frame makes them once per index.
struct AxisFaces {
    float u[16], v[16], n[16]; ///< the faces' terms of ProjectionTerms' sums (low faces, then high)
    double offset[16];         ///< the faces' offsets from the eye
    double gap2[8];
    int32_t nearest; ///< the cell nearest the eye (a box's gap is that of its cell nearest it)

    AxisFaces(double corner, double cellSize, double eye, double grow, double tu, double tv, double tn)
    {
        for (int k = 0; k < 8; ++k) {
            const double lo = corner + k * cellSize - grow, hi = corner + (k + 1) * cellSize + grow;
            const double g = eye < lo ? lo - eye : (eye > hi ? eye - hi : 0.0);
            gap2[k] = g * g;
            offset[k] = lo - eye;
            offset[8 + k] = hi - eye;
        }
        for (int f = 0; f < 16; ++f) {
            u[f] = float(tu * offset[f]);
            v[f] = float(tv * offset[f]);
            n[f] = float(tn * offset[f]);
        }
        nearest = int32_t(std::clamp(std::floor((eye - corner) / cellSize), 0.0, 7.0));
    }
};

/// The tight boxes of the 2^3 parts of a cube's voxels (CubeRefinement's
/// words) that hold a voxel, cube-relative and inclusive, in part order (z
/// pairs of slices, then y, then x); returns their count.  Their near2 is
/// left 0.
int partBoxes(const uint64_t words[8], PartBox out[64])
{
    int count = 0;
    for (int k = 0; k < 4; ++k) {
        const uint64_t w0 = words[2 * k], w1 = words[2 * k + 1], w = w0 | w1;
        // Bit 2i + 16j set where the 2x2 square (i, j) of the two slices holds a voxel.
        uint64_t f = w | (w >> 1);
        f |= f >> 8;
        for (uint64_t m = f & 0x0055005500550055ull; m; m &= m - 1) {
            const int at = __builtin_ctzll(m), i = (at & 7) >> 1, j = at >> 4;
            const uint32_t q = uint32_t(w >> at) & 0x303u;
            PartBox& b = out[count++];
            b.lo[0] = 2 * i + ((q & 0x101u) ? 0 : 1);
            b.hi[0] = 2 * i + ((q & 0x202u) ? 1 : 0);
            b.lo[1] = 2 * j + ((q & 0x3u) ? 0 : 1);
            b.hi[1] = 2 * j + ((q & 0x300u) ? 1 : 0);
            b.lo[2] = 2 * k + ((uint32_t(w0 >> at) & 0x303u) ? 0 : 1);
            b.hi[2] = 2 * k + ((uint32_t(w1 >> at) & 0x303u) ? 1 : 0);
            b.near2 = 0.0;
        }
    }
    return count;
}

/// The octants (4^3 voxels) of `parts` (partBoxes), each the union of its
/// parts at the nearest of them, in octant order; returns their count.
int octantBoxes(const PartBox* parts, int count, PartBox out[8])
{
    PartBox octants[8];
    bool any[8] = {};
    for (int c = 0; c < count; ++c) {
        const PartBox& b = parts[c];
        const int o = (b.lo[0] >> 2) | ((b.lo[1] >> 2) << 1) | ((b.lo[2] >> 2) << 2);
        if (any[o]) octants[o].merge(b);
        else octants[o] = b;
        any[o] = true;
    }
    int n = 0;
    for (int o = 0; o < 8; ++o)
        if (any[o]) out[n++] = octants[o];
    return n;
}

/// An orthographic camera's map from points to pixels and ray parameters:
/// linear.  A point X is origin + corner + a du + b dv + t f (f the rays'
/// unit direction), so pixel x = a - 0.5 sees it at parameter t of its own
/// ray; the rows of [du dv f]'s inverse give a, b and t.
struct OrthographicTerms {
    DVec3 base, a, b, t;
    bool valid = false;
    explicit OrthographicTerms(const RayGenerator& rays)
    {
        const DVec3 du(rays.du), dv(rays.dv), f = glm::normalize(DVec3(rays.forward));
        const double det = glm::dot(du, glm::cross(dv, f));
        valid = std::isfinite(det) && std::fabs(det) > 0.0;
        if (!valid) return;
        a = glm::cross(dv, f) / det;
        b = glm::cross(f, du) / det;
        t = glm::cross(du, dv) / det;
        base = DVec3(rays.origin) + DVec3(rays.corner);
    }
    /// The range of `row` . (X - base) over the box [lo, hi].
    void range(const DVec3& row, const DVec3& lo, const DVec3& hi, double& low, double& high) const
    {
        low = high = 0.0;
        for (int k = 0; k < 3; ++k) {
            const double p = row[k] * (lo[k] - base[k]), q = row[k] * (hi[k] - base[k]);
            low += std::min(p, q);
            high += std::max(p, q);
        }
    }
};

/// One cube as the eye sees it: its slabs along the three axes, so that a
/// box of its cells finds its distances and its image by sums and lookups.
/// Boxes: the cube whole (cell 0 of the cube's size), or the grown boxes
/// of its voxels as the start-depth map splats them (boxes()).
class CubeFromEye {
public:
    CubeFromEye(const AxisFaces& x, const AxisFaces& y, const AxisFaces& z, const ProjectionTerms& terms, double gain)
        : mAxis{&x, &y, &z}, mCx(float(terms.cx)), mCy(float(terms.cy)), mGain(gain)
    {}

    /// Cell 0 as a box: the whole cube where the cells are its size.
    PartBox firstCell() const
    {
        PartBox b{{0, 0, 0}, {0, 0, 0}, 0.0};
        b.near2 = nearest2(b);
        return b;
    }

    /// The squared distance from the eye to the farthest point of the grown box.
    double farthest2(const PartBox& b) const
    {
        double sum = 0.0;
        for (int a = 0; a < 3; ++a) {
            const double d = std::max(std::fabs(mAxis[a]->offset[b.lo[a]]), std::fabs(mAxis[a]->offset[8 + b.hi[a]]));
            sum += d * d;
        }
        return sum;
    }

    /// The bounding rectangle of the grown box's image in continuous pixel
    /// coordinates; false when a corner is not in front of the eye.  Its
    /// eight corners four at a time in float lanes (the build's baseline
    /// SSE): the lanes' rounding moves a corner by about 1e-3 pixel at
    /// most, well inside the footprints' eighth of a pixel.
    bool project(const PartBox& b, float& x0, float& y0, float& x1, float& y1) const
    {
        const int i0 = b.lo[0], i1 = 8 + b.hi[0], j0 = b.lo[1], j1 = 8 + b.hi[1];
        const int k[2] = {b.lo[2], 8 + b.hi[2]};
        const AxisFaces &fx = *mAxis[0], &fy = *mAxis[1], &fz = *mAxis[2];
        // Lanes: the corners (x low, y low), (high, low), (low, high), (high, high).
        const Float4 nxy =
            Float4{fx.n[i0], fx.n[i1], fx.n[i0], fx.n[i1]} + Float4{fy.n[j0], fy.n[j0], fy.n[j1], fy.n[j1]};
        const Float4 uxy =
            Float4{fx.u[i0], fx.u[i1], fx.u[i0], fx.u[i1]} + Float4{fy.u[j0], fy.u[j0], fy.u[j1], fy.u[j1]};
        const Float4 vxy =
            Float4{fx.v[i0], fx.v[i1], fx.v[i0], fx.v[i1]} + Float4{fy.v[j0], fy.v[j0], fy.v[j1], fy.v[j1]};
        Float4 lowX{}, highX{}, lowY{}, highY{};
        Int4 front = Int4{} - 1;
        for (int z = 0; z < 2; ++z) {
            const Float4 n = nxy + fz.n[k[z]];
            front &= n > 1e-9f;
            const Float4 w = 1.0f / n;
            const Float4 x = (uxy + fz.u[k[z]]) * w - mCx, y = (vxy + fz.v[k[z]]) * w - mCy;
            lowX = z ? (x < lowX ? x : lowX) : x;
            highX = z ? (x > highX ? x : highX) : x;
            lowY = z ? (y < lowY ? y : lowY) : y;
            highY = z ? (y > highY ? y : highY) : y;
        }
        x0 = std::min({lowX[0], lowX[1], lowX[2], lowX[3]});
        x1 = std::max({highX[0], highX[1], highX[2], highX[3]});
        y0 = std::min({lowY[0], lowY[1], lowY[2], lowY[3]});
        y1 = std::max({highY[0], highY[1], highY[2], highY[3]});
        return (front[0] & front[1] & front[2] & front[3]) && std::isfinite(x0) && std::isfinite(x1) &&
               std::isfinite(y0) && std::isfinite(y1);
    }

    /// The boxes of the voxels `words` (CubeRefinement's layout) into
    /// `out`: the cube's tight box, or its octants' where one of them would
    /// start its rays more than the gain later — or with `parts`, the tight
    /// box of each 2^3 part that holds a voxel; returns their count (none
    /// for no voxel).
    int boxes(const uint64_t words[8], bool parts, PartBox out[64]) const
    {
        const int partCount = partBoxes(words, out);
        for (int c = 0; c < partCount; ++c) out[c].near2 = nearest2(out[c]);
        if (parts) return partCount;
        // Each octant as the union of its 2^3 parts, at the nearest of them:
        // tighter than its box's distance where the surface leaves the box's
        // near corner empty.
        PartBox octants[8];
        const int n = octantBoxes(out, partCount, octants);
        std::copy(octants, octants + n, out);
        if (n == 0) return 0;
        PartBox whole = out[0];
        for (int c = 1; c < n; ++c) whole.merge(out[c]);
        if (worthSplitting(whole, out, n)) return n;
        out[0] = whole;
        return 1;
    }

private:
    /// The squared distance from the eye to the grown box `b`: per axis the
    /// gap of its slab nearest the eye (gaps fall towards the eye's slab
    /// and rise after it).
    double nearest2(const PartBox& b) const
    {
        double sum = 0.0;
        for (int a = 0; a < 3; ++a) sum += mAxis[a]->gap2[std::clamp(mAxis[a]->nearest, b.lo[a], b.hi[a])];
        return sum;
    }
    /// Whether one of `parts` lies more than the gain further than `whole`.
    bool worthSplitting(const PartBox& whole, const PartBox* parts, int count) const
    {
        const double limit = std::sqrt(whole.near2) + mGain;
        for (int c = 0; c < count; ++c)
            if (parts[c].near2 > limit * limit) return true;
        return false;
    }

    const AxisFaces* mAxis[3];
    float mCx, mCy;
    double mGain;
};

} // namespace

double StartDepthMap::growthVoxels(const Vec3& eye, const Vec3& lo, const Vec3& hi)
{
    const double scale = std::max({glm::length(DVec3(eye)), glm::length(DVec3(lo)), glm::length(DVec3(hi)), 1.0});
    return kClearanceVoxels + 1e-5 * scale;
}

StartDepthMap StartDepthMap::build(const SkipGridView& grid, const Vec3& lo, const Vec3& hi, const RayGenerator& rays,
                                   int width, int height, const CubeRefinement* refinement, Coverage coverage,
                                   Detail detail, double maxGrowth)
{
    StartDepthMap map;
    if (!grid.enabled() || width <= 0 || height <= 0) return map;
    const double grow = growthVoxels(rays.origin, lo, hi);
    if (grow > maxGrowth) return map;
    const bool orthographic = rays.orthographic != 0;
    const Projector proj = Projector::of(rays);
    const OrthographicTerms ortho(rays);
    if (orthographic ? !ortho.valid : !proj.valid) return map;
    const int block = 1 << kLog2Block;
    map.mBlocksX = (width + block - 1) / block;
    map.mBlocksY = (height + block - 1) / block;
    const float inf = std::numeric_limits<float>::infinity();
    map.mDepth.assign(size_t(map.mBlocksX) * size_t(map.mBlocksY), inf);
    const bool keepFar = coverage == Coverage::Centres;
    if (keepFar) map.mFar.assign(map.mDepth.size(), -inf);

    const DVec3 eye(rays.origin);
    const int32_t cell = int32_t(1) << grid.log2Cell;
    // Pixel p's centre projects to p; its area to [p - 1/2, p + 1/2).
    // (Coverage says why the eighth.)
    const double reach = (coverage == Coverage::Areas ? 0.5 : 0.0) + 0.125;
    const ProjectionTerms terms(proj);
    // The cubes' slabs per axis and index: as single voxels (refined cubes), and whole.
    std::vector<AxisFaces> voxelSlabs[3], cubeSlabs[3];
    for (int a = 0; a < 3 && !orthographic; ++a)
        for (int32_t i = 0; i < grid.dims[a]; ++i) {
            const double corner = double(grid.origin[a]) + double(i) * cell;
            voxelSlabs[a].emplace_back(corner, 1.0, eye[a], grow, terms.u[a], terms.v[a], terms.n[a]);
            cubeSlabs[a].emplace_back(corner, double(cell), eye[a], grow, terms.u[a], terms.v[a], terms.n[a]);
        }

    // 1. Footprints of the occupied cubes, in parallel over slices, each
    //    filed under the bands of block rows it touches (per thread).
    const int bands = (map.mBlocksY + kBandRows - 1) / kBandRows;
    using Bins = std::vector<std::vector<Footprint>>;
    tbb::enumerable_thread_specific<Bins> binsOfThread([bands] { return Bins(size_t(bands)); });
    std::atomic<bool> eyeInside{false};
    // The blocks of the pixels whose centre (area) the image rectangle
    // reaches, into f; false when they lie outside the image.
    auto clipToImage = [&](Footprint& f, float x0, float y0, float x1, float y1) {
        const double bx0 = std::ceil(x0 - reach), bx1 = std::floor(x1 + reach);
        const double by0 = std::ceil(y0 - reach), by1 = std::floor(y1 + reach);
        if (bx1 < 0.0 || by1 < 0.0 || bx0 >= width || by0 >= height) return false;
        f.bx0 = int32_t(std::max(0.0, bx0)) >> kLog2Block;
        f.by0 = int32_t(std::max(0.0, by0)) >> kLog2Block;
        f.bx1 = int32_t(std::min(double(width - 1), bx1)) >> kLog2Block;
        f.by1 = int32_t(std::min(double(height - 1), by1)) >> kLog2Block;
        return true;
    };
    auto fileFootprint = [&](const Footprint& f, Bins& out) {
        for (int band = f.by0 / kBandRows; band <= f.by1 / kBandRows; ++band) out[size_t(band)].push_back(f);
    };
    // The footprint of the grown box b of the cube seen as `cube`.
    auto splat = [&](const CubeFromEye& cube, const PartBox& b, Bins& out) {
        Footprint f{0, 0, map.mBlocksX - 1, map.mBlocksY - 1, 0.0f, inf};
        const double near = std::sqrt(b.near2);
        if (near <= grow) {
            eyeInside = true; // every ray may start at once: the map is filled so
            return;
        }
        // Shrink the depth a little for the rounding of t itself.
        f.depth = float(near * (1.0 - 1e-6) - 1e-3);
        if (keepFar) f.far = float(std::sqrt(cube.farthest2(b)) * (1.0 + 1e-6) + 1e-3);
        float x0, y0, x1, y1;
        // A footprint that did not project cleanly covers everything.
        if (cube.project(b, x0, y0, x1, y1)) {
            if (!clipToImage(f, x0, y0, x1, y1)) return;
        }
        fileFootprint(f, out);
    };
    // An orthographic camera's grown box [boxLo, boxHi] (index space): its
    // image and its rays' parameters are linear in the point, so the box's
    // corners bound both.
    auto splatOrthographic = [&](const DVec3& boxLo, const DVec3& boxHi, Bins& out) {
        const DVec3 grownLo = boxLo - grow, grownHi = boxHi + grow;
        double t0, t1, a0, a1, b0, b1;
        ortho.range(ortho.t, grownLo, grownHi, t0, t1);
        ortho.range(ortho.a, grownLo, grownHi, a0, a1);
        ortho.range(ortho.b, grownLo, grownHi, b0, b1);
        // Rays start on the image plane (t = 0): a box behind it is never met.
        if (t1 < 0.0) return;
        Footprint f{0, 0, map.mBlocksX - 1, map.mBlocksY - 1, 0.0f, inf};
        // Shrink the depth a little for the rounding of t itself.
        f.depth = float(t0 - 1e-6 * std::fabs(t0) - 1e-3);
        if (keepFar) f.far = float(t1 + 1e-6 * std::fabs(t1) + 1e-3);
        if (!clipToImage(f, float(a0 - 0.5), float(b0 - 0.5), float(a1 - 0.5), float(b1 - 0.5))) return;
        fileFootprint(f, out);
    };
    // An occupied cube of an orthographic frame: whole, or its voxels' boxes
    // (the octants' tight boxes; with Detail::Parts the 2^3 parts').
    auto splatOrthographicCube = [&](int32_t x, int32_t y, int32_t z, CubeRefinement::Answer answer,
                                     const uint64_t words[8], Bins& out) {
        const DVec3 corner(double(grid.origin[0]) + double(x) * cell, double(grid.origin[1]) + double(y) * cell,
                           double(grid.origin[2]) + double(z) * cell);
        if (answer == CubeRefinement::Answer::WholeCube) {
            splatOrthographic(corner, corner + double(cell), out);
            return;
        }
        PartBox parts[64], octants[8];
        int n = partBoxes(words, parts);
        const PartBox* boxes = parts;
        if (detail != Detail::Parts) {
            n = octantBoxes(parts, n, octants);
            boxes = octants;
        }
        for (int c = 0; c < n; ++c) {
            const PartBox& b = boxes[c];
            splatOrthographic(corner + DVec3(b.lo[0], b.lo[1], b.lo[2]),
                              corner + DVec3(b.hi[0] + 1, b.hi[1] + 1, b.hi[2] + 1), out);
        }
    };
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, grid.dims[2]), [&](const tbb::blocked_range<int32_t>& r) {
        Bins& out = binsOfThread.local();
        for (int32_t z = r.begin(); z != r.end(); ++z) {
            for (int32_t y = 0; y < grid.dims[1]; ++y) {
                const uint8_t* row = grid.distance + (int64_t(z) * grid.dims[1] + y) * grid.dims[0];
                for (int32_t x = 0; x < grid.dims[0]; ++x) {
                    if (row[x] != 0) continue;
                    uint64_t words[8];
                    const CubeRefinement::Answer answer =
                        refinement ? refinement->refine((int64_t(z) * grid.dims[1] + y) * grid.dims[0] + x, words)
                                   : CubeRefinement::Answer::WholeCube;
                    if (answer == CubeRefinement::Answer::Empty) continue;
                    if (orthographic) {
                        splatOrthographicCube(x, y, z, answer, words, out);
                        continue;
                    }
                    if (answer == CubeRefinement::Answer::WholeCube) {
                        const CubeFromEye whole(cubeSlabs[0][size_t(x)], cubeSlabs[1][size_t(y)],
                                                cubeSlabs[2][size_t(z)], terms, kSplitGain);
                        splat(whole, whole.firstCell(), out);
                        continue;
                    }
                    // The voxels' boxes (refinements come only for 8^3 cubes).
                    const CubeFromEye cube(voxelSlabs[0][size_t(x)], voxelSlabs[1][size_t(y)], voxelSlabs[2][size_t(z)],
                                           terms, kSplitGain);
                    PartBox parts[64];
                    const int n = cube.boxes(words, detail == Detail::Parts, parts);
                    for (int c = 0; c < n; ++c) splat(cube, parts[c], out);
                }
            }
        }
    });
    if (eyeInside) {
        std::fill(map.mDepth.begin(), map.mDepth.end(), 0.0f);
        std::fill(map.mFar.begin(), map.mFar.end(), inf); // (none for Areas)
        return map;
    }

    // 2. The minimum per block, in parallel over the bands: each reads the
    //    footprints filed under it, and its rows of the map stay in cache.
    tbb::parallel_for(tbb::blocked_range<int>(0, bands), [&](const tbb::blocked_range<int>& r) {
        for (int band = r.begin(); band != r.end(); ++band) {
            const int row0 = band * kBandRows, row1 = std::min(map.mBlocksY, row0 + kBandRows) - 1;
            for (const Bins& bins : binsOfThread)
                for (const Footprint& f : bins[size_t(band)]) {
                    const int y0 = std::max(f.by0, row0), y1 = std::min(f.by1, row1);
                    for (int y = y0; y <= y1; ++y) {
                        float* row = map.mDepth.data() + size_t(y) * size_t(map.mBlocksX);
                        for (int x = f.bx0; x <= f.bx1; ++x) row[x] = std::min(row[x], f.depth);
                        if (!keepFar) continue;
                        float* farRow = map.mFar.data() + size_t(y) * size_t(map.mBlocksX);
                        for (int x = f.bx0; x <= f.bx1; ++x) farRow[x] = std::max(farRow[x], f.far);
                    }
                }
        }
    });
    return map;
}

bool StartDepthMap::allEmpty(int x0, int y0, int x1, int y1) const
{
    for (int by = y0 >> kLog2Block; by <= (y1 - 1) >> kLog2Block; ++by)
        for (int bx = x0 >> kLog2Block; bx <= (x1 - 1) >> kLog2Block; ++bx)
            if (mDepth[size_t(by) * size_t(mBlocksX) + size_t(bx)] != std::numeric_limits<float>::infinity())
                return false;
    return true;
}

} // namespace vdbvox
