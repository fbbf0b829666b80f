// render_kernel.h — the one ray-cast / ray-trace body, templated over a view.
//
// Runs on: host and device.  The CPU renderer (src/cpu_renderer.cpp) and the
// CUDA renderer (cuda/) instantiate shadePixel<View> for every alternative of
// VolumeView; there is no second copy of traversal or shading anywhere.
// Everything here is in index space: makeFrameParams() (frame_params.h, host)
// converts the camera and lights once per frame.
//
// View concept (see views/dense_view.h):
//   CoordBBox bounds() const;                          tight active bounds
//   template <class V> uint32_t march(const Ray&, V&)  spans nearest first,
//                                                      returns traversal steps
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/platform.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/render/light.h"
#include "vdbvox/views/normal_view.h"
#include "vdbvox/views/skip_grid.h"
#include "vdbvox/views/span.h"

#include <cfloat>
#include <cstring>
#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct PixelResult {
    Vec4 colour{0.0f};
    uint32_t steps = 0;
};

namespace detail {

/// Opacity of a stretch of length `len` (voxel units) through a voxel of
/// per-voxel alpha `a`: 1 - (1 - a)^len, so a uniform cell and its voxels
/// composite alike.
VDBVOX_HOSTDEV inline float spanOpacity(float a, float len)
{
    return a >= 1.0f ? 1.0f : 1.0f - powf(1.0f - a, len);
}

/// Keeps the first span (first-hit mode).
struct FirstHitVisitor {
    static constexpr bool kFirstSpanOnly = true;
    bool hit = false;
    Span span;
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        hit = true;
        span = s;
        return false;
    }
};

/// First hit through stored normals: keeps the first voxel whose surface
/// the ray meets, and that voxel's normal entry.  A voxel with a contour
/// (views/normal_view.h) that the ray crosses without crossing its slab is
/// passed over — the conservative voxelization put it up to a voxel in front
/// of the surface — and the walk goes on.  Voxels are taken one by one inside
/// a span (the DDA's own crossings, as the lit accumulation walks them), so
/// every backend meets and passes the same voxels; a voxel without a normal
/// (a solid's interior) or without a contour stops the ray, as before.
struct SurfaceHitVisitor {
    static constexpr bool kFirstSpanOnly = true;
    const Ray& ray;
    const NormalView& normals;
    bool hit = false;
    bool hasNormal = false;
    uint32_t entry = 0;  ///< the hit voxel's entry (NormalView::entryIn) when hasNormal
    uint32_t passed = 0; ///< voxels passed over by their contours
    Span span;
    NormalCursor& cursor;
    /// Per brick id of the grid walked, its band (views/brick_band.h), which
    /// marchBrickGrid skips to; null: none.
    const BrickBand* bands = nullptr;

    /// 1 / the ray's direction per axis (0 where it is 0), from the first
    /// voxelExit(): the SIMD lanes test a brick's voxels without it, and
    /// three divisions per ray were a visible part of a frame's set-up.
    float inv[3];
    bool invReady = false;

    VDBVOX_HOSTDEV SurfaceHitVisitor(const Ray& r, const NormalView& n, NormalCursor& c, const BrickBand* b)
        : ray(r), normals(n), cursor(c), bands(b)
    {}

    /// Where the ray leaves voxel c (the DDA's own crossings: faceCrossing).
    VDBVOX_HOSTDEV VDBVOX_FORCEINLINE float voxelExit(const Coord& c)
    {
        if (!invReady) {
            for (int a = 0; a < 3; ++a) {
                const float d = axisOf(ray.dir, a);
                inv[a] = d != 0.0f ? 1.0f / d : 0.0f;
            }
            invReady = true;
        }
        float t = FLT_MAX;
        for (int a = 0; a < 3; ++a) {
            const float d = axisOf(ray.dir, a);
            if (d == 0.0f) continue;
            const float x = faceCrossing(float(d > 0.0f ? c[a] + 1 : c[a]), axisOf(ray.origin, a), inv[a]);
            t = x < t ? x : t;
        }
        return t;
    }

    VDBVOX_HOSTDEV bool lookup(const Coord& c, uint32_t& e) { return cursor.entry(normals, c, e); }

    /// Whether the ray, inside voxel c between t0 and t1, meets its slab.
    VDBVOX_HOSTDEV VDBVOX_FORCEINLINE bool meetsSlab(const Coord& c, uint32_t e, float t0, float t1) const
    {
        const Vec3 m = octahedronPoint(uint16_t(e & 0xFFFFu));
        float lo, hi;
        decodeContour(uint16_t(e >> 16), lo, hi);
        const Vec3 centre(float(c.x) + 0.5f, float(c.y) + 0.5f, float(c.z) + 0.5f);
        const float d0 = glm::dot(m, ray.at(t0) - centre), d1 = glm::dot(m, ray.at(t1) - centre);
        return !((d0 < lo && d1 < lo) || (d0 > hi && d1 > hi));
    }

    /// Takes voxel c, entered at t through `axis`, as the hit.
    VDBVOX_HOSTDEV void take(const Span& s, const Coord& c, float t, int8_t axis, bool known, uint32_t e)
    {
        hit = true;
        hasNormal = known;
        entry = e;
        span = s;
        span.t0 = t;
        span.voxel = c;
        span.enteredAxis = axis;
    }

    VDBVOX_HOSTDEV VDBVOX_FORCEINLINE bool operator()(const Span& s)
    {
        // Most spans are one voxel (the brick walks report voxels one by
        // one): test it on [t0, t1] without starting a DDA.
        uint32_t e = 0;
        const bool known = lookup(s.voxel, e);
        if (!known || uint16_t(e >> 16) == kNoContour) {
            take(s, s.voxel, s.t0, s.enteredAxis, known, e);
            return false;
        }
        if (voxelExit(s.voxel) >= s.t1) {
            if (meetsSlab(s.voxel, e, s.t0, s.t1)) {
                take(s, s.voxel, s.t0, s.enteredAxis, true, e);
                return false;
            }
            ++passed;
            return true;
        }
        // A uniform cell: its voxels one by one.
        DdaState dda;
        dda.startAt(ray, s.t0, s.voxel);
        float t = s.t0;
        int8_t axis = s.enteredAxis;
        while (true) {
            const float tNext = dda.nextT() < s.t1 ? dda.nextT() : s.t1;
            const Coord c(dda.c[0], dda.c[1], dda.c[2]);
            const bool has = lookup(c, e);
            if (!has || meetsSlab(c, e, t, tNext)) {
                take(s, c, t, axis, has, e);
                return false;
            }
            ++passed;
            if (tNext >= s.t1) return true;
            dda.step1();
            t = tNext;
            axis = dda.enteredAxis;
        }
    }
};

/// Any span at all blocks a shadow ray (binary occlusion).
struct OcclusionVisitor {
    static constexpr bool kFirstSpanOnly = true;
    bool occluded = false;
    VDBVOX_HOSTDEV bool operator()(const Span&)
    {
        occluded = true;
        return false;
    }
};

/// Hands `Inner` the ray's maximal runs of one value: spans that follow each
/// other (one ends where the next starts) with equal values become one span,
/// which keeps the first one's voxel and entered axis.  Why: a walk groups
/// voxels as its structure does — a uniform octree cell is one span, the same
/// voxels in a dense grid are many — and a sum or product over spans rounds
/// differently for different groupings (x^(a+b) against x^a x^b).  Over runs
/// every backend composites the same pieces between the same boundary times,
/// so translucent modes give the same pixels bit for bit.  Call finish()
/// after the march.
template <class Inner>
struct RunsOf {
    Inner& inner;
    Span run;
    bool open = false;
    bool stopped = false;
    VDBVOX_HOSTDEV explicit RunsOf(Inner& i) : inner(i) {}
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        if (open && run.t1 == s.t0 && run.value == s.value) {
            run.t1 = s.t1;
            return true;
        }
        if (open && !inner(run)) {
            open = false;
            stopped = true;
            return false;
        }
        run = s;
        open = true;
        return true;
    }
    /// Hands on the run still open (the march ended inside it).
    VDBVOX_HOSTDEV void finish()
    {
        if (open && !stopped) inner(run);
        open = false;
    }
};

/// Front-to-back compositing: C = sum a_i C_i prod_{j<i} (1 - a_j).  A voxel's
/// alpha is its opacity per voxel length, so a span of length L has opacity
/// 1 - (1 - a)^L, which makes a uniform node and its voxels composite alike.
struct AccumulateVisitor {
    Vec3 colour{0.0f};
    float transmittance = 1.0f;
    float stopAtOpacity = 0.99f;
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        const float a = s.value.af();
        const float len = s.t1 - s.t0;
        const float opacity = spanOpacity(a, len);
        colour += transmittance * opacity * Vec3(s.value.rf(), s.value.gf(), s.value.bf());
        transmittance *= 1.0f - opacity;
        return 1.0f - transmittance < stopAtOpacity;
    }
};

/// Transmittance along a shadow ray through translucent voxels, ignoring the
/// stretch inside the voxel the ray starts in (its own sample), which ends at
/// `tOwn` — also when that voxel is part of a larger uniform span.
struct TransmittanceVisitor {
    float tOwn = 0.0f;
    float transmittance = 1.0f;
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        const float t0 = s.t0 > tOwn ? s.t0 : tOwn;
        if (s.t1 <= t0) return true;
        const float a = s.value.af();
        const float len = s.t1 - t0;
        transmittance *= 1.0f - spanOpacity(a, len);
        return transmittance > 1e-3f;
    }
};

/// The transmittance from the centre `p` of a voxel (or of a block of
/// voxels, `half` its half edge) towards a light through the translucent
/// voxels between, its own voxel or block excluded.
template <class View>
VDBVOX_HOSTDEV float shadowTransmittance(const View& view, const Vec3& p, const Vec3& dir, float dist, float half,
                                         uint32_t& steps)
{
    Ray shadow;
    shadow.origin = p;
    shadow.dir = dir;
    shadow.tmin = 0.0f;
    shadow.tmax = dist;
    TransmittanceVisitor tv;
    // Where the ray leaves its own voxel or block (it starts at the centre, `half` from each face).
    float tOwn = FLT_MAX;
    for (int a = 0; a < 3; ++a) {
        const float d = axisOf(shadow.dir, a);
        if (d != 0.0f) {
            const float ta = half / (d > 0.0f ? d : -d);
            tOwn = ta < tOwn ? ta : tOwn;
        }
    }
    tv.tOwn = tOwn;
    RunsOf<TransmittanceVisitor> runs(tv);
    steps += view.march(shadow, runs);
    runs.finish();
    return tv.transmittance;
}

/// The frame's memo of shadowTransmittance per voxel and light (host only).
/// A voxel's value depends on nothing but the voxel, the light and the view,
/// so whichever thread computes it first stores exactly what every other
/// would: the image is the uncached one bit for bit, with one set of shadow
/// rays per voxel instead of one per sample that meets it.  Slots hold the
/// float's bits, kUnset until computed; relaxed atomics suffice (a racing
/// pair writes the same bits).
struct TransmittanceCache {
    static constexpr uint32_t kUnset = 0xffffffffu; // a NaN no transmittance takes
    /// `c` is the block's index (the voxel's when the block is 1).
    VDBVOX_HOSTDEV static uint32_t* slot(const FrameParams& fp, const Coord& c, int light)
    {
        if (!fp.transmittance) return nullptr;
        const int x = c.x - fp.cacheOrigin.x, y = c.y - fp.cacheOrigin.y, z = c.z - fp.cacheOrigin.z;
        if (x < 0 || y < 0 || z < 0 || x >= fp.cacheDim[0] || y >= fp.cacheDim[1] || z >= fp.cacheDim[2])
            return nullptr;
        const size_t cells = size_t(fp.cacheDim[0]) * size_t(fp.cacheDim[1]) * size_t(fp.cacheDim[2]);
        return fp.transmittance + size_t(light) * cells +
               (size_t(z) * size_t(fp.cacheDim[1]) + size_t(y)) * size_t(fp.cacheDim[0]) + size_t(x);
    }
};

/// Light reaching the centre of voxel `c` from every light (ambient included),
/// attenuated by the transmittance of the voxels between (accumulate mode with
/// shadows: the volume shadows itself).
VDBVOX_HOSTDEV inline int floorDiv(int v, int k)
{
    return v >= 0 ? v / k : -((-v + k - 1) / k);
}

template <class View>
VDBVOX_HOSTDEV Vec3 inScattered(const View& view, const FrameParams& fp, const Coord& c, uint32_t& steps)
{
    // The light is taken at the centre of the voxel's block (the voxel itself when the block is 1).
    const int k = fp.shadowBlock;
    const Coord block = k == 1 ? c : Coord(floorDiv(c.x, k), floorDiv(c.y, k), floorDiv(c.z, k));
    const float half = 0.5f * float(k);
    const Vec3 p(float(block.x * k) + half, float(block.y * k) + half, float(block.z * k) + half);
    Vec3 light = fp.ambient;
    for (int i = 0; i < fp.lightCount; ++i) {
        const PointLight& L = fp.lights[i];
        Vec3 toLight = L.position - p;
        const float dist = glm::length(toLight);
        if (dist <= 0.0f) continue;
        const float falloff = L.falloff(dist);
        if (falloff <= 0.0f) continue;
        float transmittance;
#if defined(__CUDA_ARCH__)
        transmittance = shadowTransmittance(view, p, toLight / dist, dist, half, steps);
#else
        uint32_t* slot = TransmittanceCache::slot(fp, block, i);
        const uint32_t known = slot ? __atomic_load_n(slot, __ATOMIC_RELAXED) : TransmittanceCache::kUnset;
        if (known != TransmittanceCache::kUnset) {
            std::memcpy(&transmittance, &known, sizeof known);
        } else {
            transmittance = shadowTransmittance(view, p, toLight / dist, dist, half, steps);
            if (slot) {
                uint32_t bits;
                std::memcpy(&bits, &transmittance, sizeof bits);
                __atomic_store_n(slot, bits, __ATOMIC_RELAXED);
            }
        }
#endif
        light += L.colour * (L.intensity * falloff * transmittance);
    }
    return light;
}

/// Front-to-back compositing of lit samples (accumulate with shadows).  The
/// light differs from voxel to voxel even inside a uniform cell, so a span is
/// walked voxel by voxel (with the DDA's crossing arithmetic): every backend
/// lights the same voxels the same way.
template <class View>
struct LitAccumulateVisitor {
    const View& view;
    const FrameParams& fp;
    const Ray& ray;
    uint32_t& steps;
    Vec3 colour{0.0f};
    float transmittance = 1.0f;
    VDBVOX_HOSTDEV LitAccumulateVisitor(const View& v, const FrameParams& f, const Ray& r, uint32_t& s)
        : view(v), fp(f), ray(r), steps(s)
    {}
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        const float a = s.value.af();
        const Vec3 albedo(s.value.rf(), s.value.gf(), s.value.bf());
        DdaState dda;
        dda.startAt(ray, s.t0, s.voxel);
        float t = s.t0;
        while (t < s.t1) {
            const float tNext = dda.nextT() < s.t1 ? dda.nextT() : s.t1;
            const float len = tNext - t;
            const float opacity = spanOpacity(a, len);
            const Coord c(dda.c[0], dda.c[1], dda.c[2]);
            colour += transmittance * opacity * albedo * inScattered(view, fp, c, steps);
            transmittance *= 1.0f - opacity;
            if (1.0f - transmittance >= fp.opacityThreshold) return false;
            if (tNext >= s.t1) break;
            dda.step1();
            t = tNext;
        }
        return true;
    }
};

/// Path-length-weighted sums for the X-ray (average) mode.
struct AverageVisitor {
    Vec3 weightedColour{0.0f};
    float weightedAlpha = 0.0f;
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        const float w = (s.t1 - s.t0) * s.value.af();
        weightedColour += w * Vec3(s.value.rf(), s.value.gf(), s.value.bf());
        weightedAlpha += w;
        return true;
    }
};

/// Maximum intensity projection: the sample of largest luminance.
struct MaxVisitor {
    float best = -1.0f;
    Rgba8 value;
    VDBVOX_HOSTDEV bool operator()(const Span& s)
    {
        const float lum = (0.2126f * s.value.rf() + 0.7152f * s.value.gf() + 0.0722f * s.value.bf()) * s.value.af();
        if (lum > best) {
            best = lum;
            value = s.value;
        }
        return true;
    }
};

/// Where the ray enters voxel `c` and through which face (-1: it starts inside).
/// Computed from the voxel's own box, so every backend that reports the same
/// voxel shades the same point bit for bit, however it reached the voxel.
VDBVOX_HOSTDEV inline float voxelEntry(const Ray& ray, const Coord& c, int& axis)
{
    float tEntry = ray.tmin;
    axis = -1;
    for (int a = 0; a < 3; ++a) {
        const float d = axisOf(ray.dir, a);
        if (d == 0.0f) continue;
        const float lo = float(c[a]);
        const float face = d > 0.0f ? lo : lo + 1.0f;
        const float t = (face - axisOf(ray.origin, a)) / d;
        if (t > tEntry) {
            tEntry = t;
            axis = a;
        }
    }
    return tEntry;
}

/// The thesis's cube-face normal: the outward normal of the entered face.
VDBVOX_HOSTDEV inline Vec3 cubeFaceNormal(int axis, const Vec3& dir)
{
    if (axis < 0) return -dir;
    Vec3 n(0.0f);
    const float sgn = axisOf(dir, axis) > 0.0f ? -1.0f : 1.0f;
    if (axis == 0) n.x = sgn;
    else if (axis == 1) n.y = sgn;
    else n.z = sgn;
    return n;
}

/// Smooth normal from the occupancy of the 26 neighbours (central differences
/// summed over the 3x3 faces of the neighbourhood: a Sobel-style gradient).
/// Falls back to `fallback` where the gradient vanishes or faces away.
template <class View>
VDBVOX_HOSTDEV Vec3 gradientNormal(const View& view, const Coord& c, const Vec3& dir, const Vec3& fallback)
{
    Vec3 g(0.0f);
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if (dx == 0 && dy == 0 && dz == 0) continue;
                if (view.value(Coord(c.x + dx, c.y + dy, c.z + dz)).isEmpty()) continue;
                g += Vec3(float(dx), float(dy), float(dz));
            }
    const float len2 = glm::dot(g, g);
    if (len2 <= 0.0f) return fallback;
    const Vec3 n = -g / sqrtf(len2); // occupancy grows inwards: the normal points out
    return glm::dot(n, dir) < 0.0f ? n : fallback;
}

/// How far (voxels) a smooth-shaded hit's shadow ray starts from the cubes
/// (SurfaceShader::ShadowStart).
constexpr float kShadowBiasVoxels = 1.0f;

/// The lighting of one surface hit, one light at a time, so that whoever
/// walks the shadow rays (shadeSurface() below, one after the other; the CPU
/// renderer's SIMD lanes, interleaved with other pixels' rays) adds the same
/// terms in the same order.  Use: construct; while nextShadowRay() hands out
/// a ray, answer it with shadowAnswer(); then colour().
struct SurfaceShader {
    Vec3 albedo;
    Vec3 p;          ///< where the ray enters the hit voxel (its own box: voxelEntry)
    Vec3 n;          ///< the shading normal
    Vec3 faceNormal; ///< the entered face's; shadow rays leave off it
    /// Where shadow rays start (a smooth normal on cubes needs a bias).
    enum class ShadowStart : uint8_t { OffFace, PastFirstVoxel, OffNormal } shadowStart = ShadowStart::OffFace;
    Vec3 light;         ///< ambient plus every light let through so far
    int next = 0;       ///< the next light to consider
    Vec3 pending{0.0f}; ///< the contribution of the light whose shadow ray is out

    /// `storedNormal`: the hit voxel's stored normal entry (NormalView::entryIn),
    /// null where it has none or the frame shades without stored normals.
    template <class View>
    VDBVOX_HOSTDEV SurfaceShader(const View& view, const FrameParams& fp, const Ray& ray, const Span& s,
                                 const uint32_t* storedNormal)
        : albedo(s.value.rf(), s.value.gf(), s.value.bf()), light(fp.ambient)
    {
        int axis = -1;
        p = ray.at(voxelEntry(ray, s.voxel, axis));
        faceNormal = cubeFaceNormal(axis, ray.dir);
        if (storedNormal) {
            n = decodeOctahedral(uint16_t(*storedNormal & 0xFFFFu));
            // Two-sided, as the polygon baseline shades: a thin or open surface
            // seen from its back faces the viewer too.
            if (glm::dot(n, ray.dir) > 0.0f) n = -n;
            // A smooth normal on cubes: a shadow ray off the cube face would
            // find the staircase of neighbouring cubes that the smooth
            // surface does not have.  A voxel with a contour (a mesh's slab)
            // ignores what lies within one voxel along the ray; one with a
            // normal alone starts a voxel off the surface along it.  Measured
            // (docs/ARCHITECTURE.md, "Shadow rays of smooth-shaded cubes"): a
            // procedural sphere lit from above the camera, 14% of its pixels
            // in shadow off the face, 0.3% off the normal; the bunny's single
            // shadowed pixels 144 -> 61 (Embree: 8).
            shadowStart =
                uint16_t(*storedNormal >> 16) != kNoContour ? ShadowStart::PastFirstVoxel : ShadowStart::OffNormal;
        } else {
            n = fp.gradientNormals ? gradientNormal(view, s.voxel, ray.dir, faceNormal) : faceNormal;
            // The neighbours' gradient is as smooth (the sphere: 13% -> 0.4%).
            if (fp.gradientNormals && n != faceNormal) shadowStart = ShadowStart::OffNormal;
        }
    }

    /// Adds the lights that need no shadow ray and stops at the next one that
    /// does, handing out its ray; false once every light is done.
    VDBVOX_HOSTDEV bool nextShadowRay(const FrameParams& fp, Ray& shadow)
    {
        for (; next < fp.lightCount; ++next) {
            const PointLight& L = fp.lights[next];
            Vec3 toLight;
            float dist = 0.0f;
            const float weight = L.lambert(p, n, toLight, dist);
            if (weight <= 0.0f) continue;
            if (!fp.shadows) {
                light += L.colour * weight;
                continue;
            }
            // Start just outside the hit face so the ray does not find its own
            // voxel (off the hit face, whatever normal shades it), or as
            // shadowStart says.
            shadow.origin = p + faceNormal * 1e-3f;
            if (shadowStart == ShadowStart::OffNormal) {
                shadow.origin = p + n * kShadowBiasVoxels;
                toLight = L.position - shadow.origin;
                dist = glm::length(toLight);
                if (!(dist > 0.0f)) {
                    light += L.colour * weight;
                    continue;
                }
                toLight /= dist;
            }
            shadow.dir = toLight;
            shadow.tmin = 0.0f;
            shadow.tmax = dist;
            if (fp.lightClearance) {
                // Nothing lies within the light's clearance: the ray stops short
                // of it, and one that would start inside it is let through.
                shadow.tmax = fp.lightClearance[next].shadowRayEnd(
                    shadowStart == ShadowStart::OffNormal ? shadow.origin : p, dist);
                if (!(shadow.tmax > 0.0f)) {
                    light += L.colour * weight;
                    continue;
                }
            }
            if (shadowStart == ShadowStart::PastFirstVoxel) {
                if (!(shadow.tmax > kShadowBiasVoxels)) {
                    light += L.colour * weight;
                    continue;
                }
                shadow.origin += shadow.dir * kShadowBiasVoxels;
                shadow.tmax -= kShadowBiasVoxels;
            }
            pending = L.colour * weight;
            ++next;
            return true;
        }
        return false;
    }

    /// Whether the last shadow ray handed out met something on its way.
    VDBVOX_HOSTDEV void shadowAnswer(bool occluded)
    {
        if (!occluded) light += pending;
    }

    VDBVOX_HOSTDEV Vec3 colour() const { return albedo * light; }
};

/// The lit colour of the surface hit of span `s`, its shadow rays walked one
/// after the other; `storedNormal` as for SurfaceShader.
template <class View>
VDBVOX_HOSTDEV Vec3 shadeSurface(const View& view, const FrameParams& fp, const Ray& ray, const Span& s,
                                 const uint32_t* storedNormal, uint32_t& steps)
{
    SurfaceShader shader(view, fp, ray, s, storedNormal);
    Ray shadow;
    while (shader.nextShadowRay(fp, shadow)) {
        if (fp.normals.enabled()) {
            // Through the contours, as the primary ray: the voxels it passed
            // before this one stand in front of the surface, and would shadow it.
            NormalCursor cursor;
            SurfaceHitVisitor occ(shadow, fp.normals, cursor, fp.brickBands);
            steps += view.march(shadow, occ) + occ.passed;
            shader.shadowAnswer(occ.hit);
        } else {
            OcclusionVisitor occ;
            steps += view.march(shadow, occ);
            shader.shadowAnswer(occ.occluded);
        }
    }
    return shader.colour();
}

/// Where every primary ray of the pixels [x0, x1) x [y0, y1) may start: a
/// parameter T such that, for each of their rays, the points at parameters
/// [0, T] lie at least half a voxel (plus a rounding margin) from every voxel
/// that may be occupied.  0 when nothing is known.
///
/// One march along the tile's central ray stands in for all of them (a beam,
/// after Laine & Karras's beam optimisation, driven here by the skip grid's
/// distances instead of a coarse render).  Ray generator directions are unit
/// vectors, so every ray's parameter is its distance from its origin and a
/// pixel ray at s lies within w0 + w s + L |s - t| (L-infinity) of the central
/// ray at t, where w bounds the angle between their directions (the tile's
/// directions are the convex cone of its four corner rays, so the corners
/// bound it), w0 the distance between their origins (orthographic cameras)
/// and L = |dir|_inf.  A step from t therefore keeps every pixel ray clear up
/// to t + (R - margin - w0 - w t) / (w + L), where R is the clearance at the
/// central point.  Used by the CPU renderer once per tile where it builds no
/// start-depth map (an eye too far off for one: start_depth.h); the jumps are
/// added to `steps`.
template <class View>
VDBVOX_HOSTDEV float tileMarchStart(const View& view, const FrameParams& fp, int x0, int y0, int x1, int y1,
                                    uint32_t& steps)
{
    if (!fp.skip.enabled() || view.bounds().empty()) return 0.0f;
    const Ray corner[4] = {fp.rays.ray(x0, y0), fp.rays.ray(x1 - 1, y0), fp.rays.ray(x1 - 1, y1 - 1),
                           fp.rays.ray(x0, y1 - 1)};
    Vec3 origin(0.0f), dirSum(0.0f);
    for (const Ray& r : corner) {
        origin += 0.25f * r.origin;
        dirSum += r.dir;
    }
    const float dirLength = glm::length(dirSum);
    if (!(dirLength > 0.0f)) return 0.0f;
    const Vec3 dir = dirSum / dirLength;
    float w = 0.0f, w0 = 0.0f;
    for (const Ray& r : corner) {
        w = fmaxf(w, glm::length(r.dir - dir));
        const Vec3 off = glm::abs(r.origin - origin);
        w0 = fmaxf(w0, fmaxf(off.x, fmaxf(off.y, off.z)));
    }
    // Float rounding of the bounds above and of every point a pixel ray later
    // computes: a relative and an absolute allowance.
    w = w * 1.001f + 1e-6f;
    const float L = fmaxf(fabsf(dir.x), fmaxf(fabsf(dir.y), fabsf(dir.z)));
    Vec3 lo, hi;
    indexBoxCorners(view.bounds(), lo, hi);
    const float scale = fmaxf(fmaxf(glm::length(origin), glm::length(lo)), glm::length(hi));
    const float margin = 0.5f + 1e-5f * scale + 1.0f / 64.0f;
    float t = 0.0f;
    for (int i = 0; i < 256; ++i) {
        const float R = fp.skip.clearance(origin + dir * t, lo, hi);
        const float dt = (R - margin - w0 - w * t) / (w + L);
        if (!(dt * L >= 1.0f)) break; // less than a voxel: the rays' own jumps do better
        t += dt;
        ++steps;
    }
    return t;
}

/// Where the view should start marching a primary ray: past the empty space
/// that `clearUntil` (the block's start depth or the tile's beam) or else the
/// skip grid vouch for (ray.tmin itself when there is no grid).  The jumps
/// are added to `steps`.
template <class View>
VDBVOX_HOSTDEV float marchStart(const View& view, const FrameParams& fp, const Ray& ray, float clearUntil,
                                uint32_t& steps)
{
    if (!fp.skip.enabled()) return ray.tmin;
    Vec3 lo, hi;
    indexBoxCorners(view.bounds(), lo, hi);
    float t0 = 0.0f, t1 = 0.0f;
    if (!clipRayToBox(ray, lo, hi, t0, t1)) return ray.tmin;
    // Past the given start the ray is clear of every voxel, and so close to
    // the first occupied cube that the skip grid's jumps cost more than they
    // save (measured: docs/ARCHITECTURE.md, "Render acceleration").
    if (clearUntil > t0) return clearUntil;
    const uint32_t before = steps;
    const float t = fp.skip.skip(ray, t0, t1, steps);
    const bool jumped = steps != before;
    // Without a jump keep the ray's own start: the clip's t0 can equal the
    // entry of a voxel on the bounds' face, and shading must not see the ray
    // starting there (it would take the ray to begin inside the voxel).  After
    // a jump the start is half a voxel clear of every voxel.
    return jumped ? t : ray.tmin;
}

/// The primary ray of pixel (x, y), marched from where marchStart() lets it
/// start (`clearUntil` as there; the jumps are added to `skipSteps`).
template <class View>
VDBVOX_HOSTDEV Ray primaryRay(const View& view, const FrameParams& fp, int x, int y, float clearUntil,
                              uint32_t& skipSteps)
{
    Ray ray = fp.rays.ray(x, y);
    ray.tmin = marchStart(view, fp, ray, clearUntil, skipSteps);
    return ray;
}

/// The pixel of a first-hit walk that `v` watched: the lit surface, or the
/// background.  Adds the voxels passed over and the shadow rays' steps.
template <class View>
VDBVOX_HOSTDEV Vec4 shadeFirstHit(const View& view, const FrameParams& fp, const Ray& ray, const SurfaceHitVisitor& v,
                                  uint32_t& steps)
{
    steps += v.passed;
    if (!v.hit) return fp.background;
    return Vec4(shadeSurface(view, fp, ray, v.span, v.hasNormal ? &v.entry : nullptr, steps), 1.0f);
}
template <class View>
VDBVOX_HOSTDEV Vec4 shadeFirstHit(const View& view, const FrameParams& fp, const Ray& ray, const FirstHitVisitor& v,
                                  uint32_t& steps)
{
    return v.hit ? Vec4(shadeSurface(view, fp, ray, v.span, nullptr, steps), 1.0f) : fp.background;
}

} // namespace detail

/// Colour of pixel (x, y), composited over fp.background, and its traversal cost.
/// `clearUntil`: a parameter before which the ray meets nothing, clear of
/// every voxel (the block's StartDepthMap value or the tile's
/// tileMarchStart; 0 for none); `clearAfter`: one after which it meets
/// nothing (the block's StartDepthMap::farAt), which ends first-hit walks
/// that pass a surface and miss.  Compositing modes keep the ray's own end: a span cut short there
/// would composite differently.  `normalCursor`: the caller's memo of the
/// stored-normal brick last used (one per tile; null: one per ray).
template <class View>
VDBVOX_HOSTDEV PixelResult shadePixel(const View& view, const FrameParams& fp, int x, int y, float clearUntil = 0.0f,
                                      float clearAfter = FLT_MAX, NormalCursor* normalCursor = nullptr)
{
    PixelResult out;
    // The ray is marched from where the skip grid lets it start.  Shading may
    // see that start too: nothing lies before it, and it is never past the
    // entry of any voxel (only the average mode's path length needs the
    // original start, below).
    uint32_t skipSteps = 0;
    Ray ray = detail::primaryRay(view, fp, x, y, clearUntil, skipSteps);
    const Vec4& bg = fp.background;
    switch (fp.mode) {
    case RenderMode::First: {
        if (clearAfter < ray.tmax) ray.tmax = clearAfter; // shading reads only the start
        if (fp.normals.enabled()) {
            NormalCursor ownCursor;
            detail::SurfaceHitVisitor v(ray, fp.normals, normalCursor ? *normalCursor : ownCursor, fp.brickBands);
            out.steps = view.march(ray, v);
            out.colour = detail::shadeFirstHit(view, fp, ray, v, out.steps);
            break;
        }
        detail::FirstHitVisitor v;
        out.steps = view.march(ray, v);
        out.colour = detail::shadeFirstHit(view, fp, ray, v, out.steps);
        break;
    }
    case RenderMode::Accumulate: {
        if (fp.shadows && fp.lightCount > 0) {
            uint32_t shadowSteps = 0;
            detail::LitAccumulateVisitor<View> v(view, fp, ray, shadowSteps);
            detail::RunsOf<detail::LitAccumulateVisitor<View>> runs(v);
            out.steps = view.march(ray, runs);
            runs.finish();
            out.steps += shadowSteps;
            const float t = v.transmittance;
            out.colour = Vec4(v.colour + t * Vec3(bg), (1.0f - t) + t * bg.w);
            break;
        }
        detail::AccumulateVisitor v;
        v.stopAtOpacity = fp.opacityThreshold;
        detail::RunsOf<detail::AccumulateVisitor> runs(v);
        out.steps = view.march(ray, runs);
        runs.finish();
        const float t = v.transmittance;
        out.colour = Vec4(v.colour + t * Vec3(bg), (1.0f - t) + t * bg.w);
        break;
    }
    case RenderMode::Average: {
        detail::AverageVisitor v;
        detail::RunsOf<detail::AverageVisitor> runs(v);
        out.steps = view.march(ray, runs);
        runs.finish();
        Vec3 lo, hi;
        indexBoxCorners(view.bounds(), lo, hi);
        Ray whole = ray;
        whole.tmin = fp.rays.ray(x, y).tmin; // the camera's own start
        float t0 = 0.0f, t1 = 0.0f;
        const float length = clipRayToBox(whole, lo, hi, t0, t1) ? t1 - t0 : 0.0f;
        if (length > 0.0f && v.weightedAlpha > 0.0f) {
            const Vec3 c = v.weightedColour / length;
            const float a = v.weightedAlpha / length;
            out.colour = Vec4(c + (1.0f - a) * Vec3(bg), a + (1.0f - a) * bg.w);
        } else {
            out.colour = bg;
        }
        break;
    }
    case RenderMode::Max: {
        detail::MaxVisitor v;
        out.steps = view.march(ray, v);
        // The brightest sample as it is: its colour at its own opacity, over
        // the background (an opaque voxel shows its colour; a thin fog's
        // densest voxel shows how dense it is, not a flat silhouette).
        if (v.best >= 0.0f) {
            const float a = v.value.af();
            out.colour =
                Vec4(a * Vec3(v.value.rf(), v.value.gf(), v.value.bf()) + (1.0f - a) * Vec3(bg), a + (1.0f - a) * bg.w);
        } else {
            out.colour = bg;
        }
        break;
    }
    }
    out.steps += skipSteps;
    return out;
}

} // namespace vdbvox
