// packet_march.h — first-hit rays in SIMD lanes: the brick DDA of
// views/brick_march.h for sixteen rays at once in the AVX-512 copy, eight in
// the AVX2 copy (four in the x86-64-v2 copy),
// and the CPU renderer's tile loop that streams a tile's pixels through them.
//
// Runs on: host (x86-64 with GCC or Clang).  Included by cpu_renderer.cpp once
// per instruction set, inside namespace vdbvox::packet, with
//   VDBVOX_PACKET_ISA     the namespace of this copy (sse4, avx2, avx512),
//   VDBVOX_PACKET_TARGET  its function attribute (empty for the build's own
//                         x86-64-v2; __attribute__((target("avx2"))), ...),
//   VDBVOX_PACKET_AVX2    1 in the AVX2 copy,
//   VDBVOX_PACKET_AVX512  1 in the AVX-512 copy (F, DQ, BW, VL).  AVX-512
//                         has fused multiply-adds, and the walk must round
//                         as the scalar one does: the including file is
//                         compiled with -ffp-contract=off.
// A lane is a 32-bit element of a GCC/Clang vector type as wide as the copy's
// register: 16 in a zmm, 8 in a ymm, 4 in an xmm, from the same source.  The
// renderer picks a copy at run time (cpuHasAvx512(), cpuHasAvx2();
// RenderSettings::simd).  Only the functions in here carry the copy's
// attribute: the lane helpers are
// force-inlined into the few out-of-line ones (the entry points at the end,
// preparePixelRays, shadeHits), whose names lie in this copy's own namespace,
// and everything they call outside (the views' grids, the visitors, the
// scalar shading, shadow rays) keeps the build's baseline code, so the
// linker never has an AVX2 body to hand to a CPU without it for a function
// the baseline also defines.
//
// Why it is exact.  A lane does what marchBrickGrid() does for its ray, step
// for step: the same crossings (faceCrossing's one subtract and multiply per
// face, in vector form; neither instruction set has a fused multiply-add to
// contract them into), the same lowest-axis tie rule, the same step count.
// What is rare or irregular runs per lane through the scalar code itself:
// the voxel search on entering a cube (voxelOnEnteringCube), cell steps
// (crossBrickGridCell), colours and the visitor.  Tests compare every view's
// pixels and step images both ways, and the spans of tie-prone rays
// (walkFirstHits(), cpu_renderer.h).
//
// Why lanes rather than fixed packets.  A ray's walk takes from one step to
// hundreds; a packet that waits for its slowest ray leaves most lanes idle.
// Here a lane whose ray ends takes its next ray — the tile's next pixel, or
// in a frame with shadows the round's next shadow ray — while the others go
// on (a ray stream, as wavefront tracers keep their lanes full), so every
// step() has nearly all lanes busy: measured 7.9 of 8 on the bunny at 1080p.
// Rays of one tile cross the same cubes, which keeps the tables in cache
// either way.
//
// Why shadow rays wait for a round.  A frame with shadows first walks a
// tile's primary rays, keeping its hits (DeferredHits), then sets their
// shading and shadow rays up kLanes at a time and streams each light's
// shadow rays through the lanes (lightDeferredHits).  Set up one hit at a
// time between the walk's steps, as they were before 2026-12-25, the scalar
// shading, shadow-ray start, light clearance and box entry took about as
// long as the shadow rays' walk; in rounds the bunny's frame with shadows
// went from 1.09-1.14x Embree's 16-wide packets to 0.82-0.90x (AMD EPYC,
// 1080p, 2 threads, interleaved in one process).
//
// What it gains, and why not more (docs/BENCHMARKS.md has the figures).  The
// AVX2 copy loads cube kinds, values and occupancy bits with gathers, so a
// step has no data-dependent branch; it is about 10% faster than one ray at
// a time on the bunny, not the 2-4x SIMD widths suggest: a step of the
// two-level DDA is a few dependent integer and float operations per axis,
// and in lanes every step does the work of both levels and all three axes
// under masks (about 250 instructions per step of eight rays against about
// 35 cycles per scalar step).  Perspective frames set their primary rays
// up eight at a time too (preparePixelRays), which took another ~9% off the
// frame, and frames without shadows or gradient normals light their hits
// eight at a time (shadeHits): 8% off the bunny's, 11% off an armadillo view
// that the surface fills.  The AVX-512 copy, sixteen lanes with gathers under
// k-masks, is another 10-11% off the bunny's first hit with and without
// shadows (AMD EPYC, 2026-12-24).  The x86-64-v2 copy (no gathers, four lanes)
// is slower than single rays; it stays as the portable form of the same
// walk that the tests hold to the scalar one, and `--simd auto` does not
// take it.

#ifndef VDBVOX_PACKET_LANES_DEFINED
#define VDBVOX_PACKET_LANES_DEFINED
#include "vdbvox/render/accel/brick_normals.h"

#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility> // std::declval

namespace vdbvox::packet {

/// Whether a brick grid offers the arrays behind kind() and value()
/// (kinds(), values()), and its occupancy as bit masks (brickWords()):
/// then the AVX2 lanes load them with gathers.
template <class Grid, class = void>
struct HasTableArrays : std::false_type {};
template <class Grid>
struct HasTableArrays<Grid, std::void_t<decltype(std::declval<const Grid&>().kinds())>> : std::true_type {};
template <class Grid>
using HasBrickWords = GridHasBrickWords<Grid>; // render/accel/brick_normals.h

} // namespace vdbvox::packet
#endif // VDBVOX_PACKET_LANES_DEFINED

// Lanes pass between force-inlined functions only, never through a call, so
// the x86-64-v2 copy's note that 32-byte vectors change the calling
// convention does not apply.  (Not popped: GCC reports it where the including
// file's templates are instantiated, at its end.)
#pragma GCC diagnostic ignored "-Wpsabi"

namespace vdbvox::packet::VDBVOX_PACKET_ISA {

/// Rays in flight at once: a register's worth of 32-bit lanes (16 in a zmm,
/// 8 in a ymm, 4 in an xmm), each taking the tile's next pixel as it frees.
#if VDBVOX_PACKET_AVX512
constexpr int kLanes = 16;
#elif VDBVOX_PACKET_AVX2
constexpr int kLanes = 8;
#else
constexpr int kLanes = 4;
#endif
using Floats = float __attribute__((vector_size(4 * kLanes)));
using Ints = int32_t __attribute__((vector_size(4 * kLanes)));
using UInts = uint32_t __attribute__((vector_size(4 * kLanes)));
#if VDBVOX_PACKET_AVX512
using Int32Half = int32_t __attribute__((vector_size(32))); ///< half of the lanes (a ymm)
using Int64s = int64_t __attribute__((vector_size(64)));    ///< eight 64-bit lanes (a zmm)
#endif

/// Bit i set where lane i of the mask is set (all ones).
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE unsigned laneBits(Ints mask)
{
#if VDBVOX_PACKET_AVX512
    return unsigned(_mm512_movepi32_mask(__m512i(mask)));
#elif VDBVOX_PACKET_AVX2
    return unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(__m256i(mask))));
#else
    return unsigned(_mm_movemask_ps(_mm_castsi128_ps(__m128i(mask))));
#endif
}

VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints splat(int32_t v)
{
    return Ints{} + v;
}
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats splat(float v)
{
    return Floats{} + v;
}

/// The mask of the lanes whose bits are set in `bits`.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints lanesOf(unsigned bits)
{
#if VDBVOX_PACKET_AVX512
    const Ints laneBit = {1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768};
#elif VDBVOX_PACKET_AVX2
    const Ints laneBit = {1, 2, 4, 8, 16, 32, 64, 128};
#else
    const Ints laneBit = {1, 2, 4, 8};
#endif
    return (splat(int32_t(bits)) & laneBit) != 0;
}

// Lane i := x.  A store into a vector in memory followed by a load of the
// whole vector stalls store forwarding, and a lane's ray is loaded once per
// ray; a broadcast and a blend stay in registers.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void setLane(Ints& v, int i, int32_t x)
{
    v = lanesOf(1u << i) ? splat(x) : v;
}
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void setLane(Floats& v, int i, float x)
{
    v = lanesOf(1u << i) ? splat(x) : v;
}

/// faceCrossing() of the integer planes `face` per lane; FLT_MAX where the
/// ray is parallel to the axis (`flat`).
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats crossing(Ints face, Floats origin, Floats inv, Ints flat)
{
    const Floats t = (__builtin_convertvector(face, Floats) - origin) * inv;
    return flat ? splat(FLT_MAX) : t;
}

/// The axis of the smallest of e[0..2] per lane, the lowest axis on ties
/// (the scalar walks' rule), and that smallest value.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints firstExit(const Floats e[3], Floats& tNext)
{
    Ints axis = splat(0);
    Floats best = e[0];
    const Ints m1 = e[1] < best;
    axis = m1 ? splat(1) : axis;
    best = m1 ? e[1] : best;
    const Ints m2 = e[2] < best;
    axis = m2 ? splat(2) : axis;
    tNext = m2 ? e[2] : best;
    return axis;
}

/// sqrtf and floorf per lane (the scalar functions' results bit for bit).
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats sqrtLanes(Floats v)
{
#if VDBVOX_PACKET_AVX512
    return Floats(_mm512_mask_sqrt_ps(__m512(v), __mmask16(0xFFFF), __m512(v)));
#elif VDBVOX_PACKET_AVX2
    return Floats(_mm256_sqrt_ps(__m256(v)));
#else
    return Floats(_mm_sqrt_ps(__m128(v)));
#endif
}
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats floorLanes(Floats v)
{
#if VDBVOX_PACKET_AVX512
    return Floats(
        _mm512_mask_roundscale_ps(__m512(v), __mmask16(0xFFFF), __m512(v), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
#elif VDBVOX_PACKET_AVX2
    return Floats(_mm256_floor_ps(__m256(v)));
#else
    return Floats(_mm_floor_ps(__m128(v)));
#endif
}

/// fabsf per lane.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats absLanes(Floats v)
{
    return Floats(Ints(v) & splat(0x7FFFFFFF));
}

/// octahedronPoint() per lane: the point of the octahedron a 16-bit code
/// stands for (its two signed bytes, folded below the equator).
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void octahedronLanes(Ints code, Floats m[3])
{
    Ints iu = (code >> 8) & splat(0xFF), iv = code & splat(0xFF);
    iu = iu >= 128 ? iu - 256 : iu;
    iv = iv >= 128 ? iv - 256 : iv;
    iu = iu < -127 ? splat(-127) : iu;
    iv = iv < -127 ? splat(-127) : iv;
    m[0] = __builtin_convertvector(iu, Floats) * (1.0f / 127.0f);
    m[1] = __builtin_convertvector(iv, Floats) * (1.0f / 127.0f);
    m[2] = (splat(1.0f) - absLanes(m[0])) - absLanes(m[1]);
    const Ints fold = m[2] < 0.0f;
    const Floats sx = m[0] >= 0.0f ? splat(1.0f) : splat(-1.0f);
    const Floats sy = m[1] >= 0.0f ? splat(1.0f) : splat(-1.0f);
    const Floats fx = (splat(1.0f) - absLanes(m[1])) * sx, fy = (splat(1.0f) - absLanes(m[0])) * sy;
    m[0] = fold ? fx : m[0];
    m[1] = fold ? fy : m[1];
}

/// decodeOctahedral() per lane, turned towards rays of direction d as
/// SurfaceShader turns a stored normal (two-sided): the same operations in
/// the same order, so the same normals.  Decoded one hit at a time as its
/// walk ended, the square root and division were 8% of a stored-normal
/// frame's samples (bunny 1080p).
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void decodeNormalLanes(Ints code, const Floats d[3], Floats n[3])
{
    octahedronLanes(code, n);
    const Floats len = sqrtLanes((n[0] * n[0] + n[1] * n[1]) + n[2] * n[2]);
    for (int a = 0; a < 3; ++a) n[a] = n[a] / len;
    const Ints away = ((n[0] * d[0] + n[1] * d[1]) + n[2] * d[2]) > 0.0f;
    for (int a = 0; a < 3; ++a) n[a] = away ? -n[a] : n[a];
}

/// One axis of the lanes' rays: what marchBrickGrid() keeps per axis for its one.
struct LaneAxis {
    Floats o, d, inv; ///< origin, direction and inverse direction
    Ints flat;        ///< all ones where the direction is 0 on this axis
    Ints up;          ///< all ones where it is positive (the far face is one further)
    Ints step;        ///< +1, -1 or 0
    Ints lo, hi;      ///< the active box
    Ints origin;      ///< the cube table's first voxel
    /// The crossing of the face ahead of cube c.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats cubeFace(Ints c) const
    {
        return crossing(origin + (c - up) * (int32_t(1) << kBrickLog2), o, inv, flat);
    }
    /// The crossing of the face ahead of voxel v.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats voxelFace(Ints v) const { return crossing(v - up, o, inv, flat); }
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints cubeOf(Ints v) const { return (v - origin) >> kBrickLog2; }
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints outside(Ints v) const { return (v < lo) | (v > hi); }
};

/// marchBrickGrid() in lanes: each lane walks its own ray, and a lane whose
/// ray has ended takes the next one (load()) while the others go on, so the
/// lanes stay full however long each ray's walk is.  One step() is one step
/// of the scalar walk for every live lane.
template <class Grid, class Visitor>
struct LaneWalk {
    using VisitorType = Visitor;
    static constexpr int32_t kSide = int32_t(1) << kBrickLog2;
    const Grid grid; ///< a copy: views hand their grid out by value
    Ints limit;
    LaneAxis ax[3];
    Ints p[3], cube[3];
    Floats cubeExit[3], voxelExit[3];
    Floats t, tEnd;
    Ints entered, brick, count;
    Ints live, fresh, inBrick, known; ///< masks
    BoxedRay boxed[kLanes];
    Visitor* visitor[kLanes];
    /// Per lane, the mask words of its brick (brickWords(); AVX2 and AVX-512 gathers only).
    alignas(64) int64_t words[kLanes] = {};
    /// Where a lane on an occupied voxel finds its normal entry: the frame's
    /// table by brick id (render/accel/brick_normals.h) where it has one,
    /// else the visitor's own lookup.  SurfaceHitVisitor walks only.
    BrickNormalsView normalBricks;
    const NormalView* normals = nullptr;
    /// Contour walks: the bands of the grid's bricks (views/brick_band.h),
    /// and per lane the parameter past which its brick holds nothing for it.
    const BrickBand* bands = nullptr;
    Floats bandEnd;
    /// Whether cube lookups may gather: the table's linear index fits the
    /// lanes' 32 bits, and its kind bytes are read as aligned 32-bit words
    /// (which never reach past the 4-byte block holding the last byte).
    bool gatherCubes = false;

    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE LaneWalk(const Grid& g, const CoordBBox& active, uint32_t maxSteps)
        : grid(g)
    {
        limit = splat(int32_t(maxSteps));
        for (int a = 0; a < 3; ++a) {
            // The active box is the view's, the same for every lane.
            ax[a] = {splat(0.0f),          splat(0.0f),          splat(0.0f),          splat(0), splat(0), splat(0),
                     splat(active.min[a]), splat(active.max[a]), splat(grid.origin[a])};
            p[a] = cube[a] = splat(0);
            cubeExit[a] = voxelExit[a] = splat(0.0f);
        }
        t = tEnd = splat(0.0f);
        entered = brick = count = splat(0);
        live = fresh = inBrick = known = splat(0);
        bandEnd = splat(FLT_MAX);
        if constexpr (HasTableArrays<Grid>::value) {
            const int64_t cubes = int64_t(grid.dims[0]) * grid.dims[1] * grid.dims[2];
            gatherCubes = cubes < (int64_t(1) << 31) && reinterpret_cast<uintptr_t>(grid.kinds()) % 4u == 0u;
        }
    }

    /// Lane i takes the ray r (clipped by BoxedRay::clip to the active box) and its visitor.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void load(int i, const BoxedRay& r, Visitor* v)
    {
        boxed[i] = r;
        visitor[i] = v;
        for (int a = 0; a < 3; ++a) {
            setLane(ax[a].o, i, r.o[a]);
            setLane(ax[a].d, i, r.d[a]);
            setLane(ax[a].inv, i, r.inv[a]);
            // The direction's sign, by the scalar walk's own tests.
            setLane(ax[a].flat, i, r.d[a] == 0.0f ? -1 : 0);
            setLane(ax[a].up, i, r.d[a] > 0.0f ? -1 : 0);
            setLane(ax[a].step, i, r.d[a] > 0.0f ? 1 : (r.d[a] < 0.0f ? -1 : 0));
            setLane(p[a], i, r.p[a]);
        }
        setLane(t, i, r.t);
        setLane(tEnd, i, r.tEnd);
        setLane(entered, i, r.enteredAxis);
        setLane(fresh, i, -1);
    }

    /// The kind and value of each lane's cube, for the lanes in `mask`.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void lookUpCubes(Ints mask, Ints& kind, Ints& value) const
    {
#if VDBVOX_PACKET_AVX512
        if constexpr (HasTableArrays<Grid>::value) {
            if (gatherCubes) {
                const Ints index = (cube[2] * grid.dims[1] + cube[1]) * grid.dims[0] + cube[0];
                const __mmask16 on = __mmask16(laneBits(mask));
                const __m512i none = _mm512_setzero_si512();
                value = Ints(_mm512_mask_i32gather_epi32(none, on, __m512i(index), grid.values(), 4));
                // The kind byte from its aligned 32-bit word.
                const Ints word = Ints(_mm512_mask_i32gather_epi32(none, on, __m512i(index >> 2), grid.kinds(), 4));
                kind = Ints(UInts(word) >> UInts((index & 3) << 3)) & 0xff;
                return;
            }
        }
#elif VDBVOX_PACKET_AVX2
        if constexpr (HasTableArrays<Grid>::value) {
            if (gatherCubes) {
                const __m256i index = __m256i((cube[2] * grid.dims[1] + cube[1]) * grid.dims[0] + cube[0]);
                const __m256i on = __m256i(mask), none = _mm256_setzero_si256();
                value =
                    Ints(_mm256_mask_i32gather_epi32(none, reinterpret_cast<const int*>(grid.values()), index, on, 4));
                // The kind byte from its aligned 32-bit word.
                const __m256i word = _mm256_mask_i32gather_epi32(none, reinterpret_cast<const int*>(grid.kinds()),
                                                                 _mm256_srli_epi32(index, 2), on, 4);
                const __m256i shift = _mm256_slli_epi32(_mm256_and_si256(index, _mm256_set1_epi32(3)), 3);
                kind = Ints(_mm256_and_si256(_mm256_srlv_epi32(word, shift), _mm256_set1_epi32(0xff)));
                return;
            }
        }
#endif
        for (unsigned b = laneBits(mask); b; b &= b - 1) {
            const int i = __builtin_ctz(b);
            const int64_t index = (int64_t(cube[2][i]) * grid.dims[1] + cube[1][i]) * grid.dims[0] + cube[0][i];
            kind[i] = grid.kind(index);
            value[i] = int32_t(grid.value(index));
        }
    }

    /// Bit i set where lane i (in `mask`) stands on an occupied voxel of its brick.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE unsigned occupiedLanes(Ints mask, const Ints rel[3]) const
    {
#if VDBVOX_PACKET_AVX512
        if constexpr (HasBrickWords<Grid>::value) {
            // Word z of the lane's brick, bit x + 8y: eight lanes per 64-bit gather.
            // (Vector arithmetic where it will do: the intrinsics for shifts,
            // widening and extraction start from GCC 12's "undefined" vectors,
            // which -Wmaybe-uninitialized reports.)
            const unsigned on = laneBits(mask);
            const Ints bit = rel[0] + rel[1] * 8;
            const Int32Half zHalf[2] = {__builtin_shufflevector(rel[2], rel[2], 0, 1, 2, 3, 4, 5, 6, 7),
                                        __builtin_shufflevector(rel[2], rel[2], 8, 9, 10, 11, 12, 13, 14, 15)};
            const Int32Half bitHalf[2] = {__builtin_shufflevector(bit, bit, 0, 1, 2, 3, 4, 5, 6, 7),
                                          __builtin_shufflevector(bit, bit, 8, 9, 10, 11, 12, 13, 14, 15)};
            unsigned set = 0;
            for (int h = 0; h < 2; ++h) {
                const Int64s z = __builtin_convertvector(zHalf[h], Int64s);
                const Int64s shift = __builtin_convertvector(bitHalf[h], Int64s);
                Int64s at;
                std::memcpy(&at, words + 8 * h, sizeof at);
                at += z << 3;
                const Int64s w = Int64s(_mm512_mask_i64gather_epi64(_mm512_setzero_si512(), __mmask8(on >> (8 * h)),
                                                                    __m512i(at), nullptr, 1));
                const __m512i b = __m512i((w >> shift) & 1);
                set |= unsigned(_mm512_test_epi64_mask(b, b)) << (8 * h);
            }
            return set;
        }
#elif VDBVOX_PACKET_AVX2
        if constexpr (HasBrickWords<Grid>::value) {
            // Word z of the lane's brick, bit x + 8y: four lanes per 64-bit gather.
            const __m256i on = __m256i(mask), z = __m256i(rel[2]), bit = __m256i(rel[0] + rel[1] * 8);
            unsigned set = 0;
            for (int h = 0; h < 2; ++h) {
                const __m128i onHalf = h ? _mm256_extracti128_si256(on, 1) : _mm256_castsi256_si128(on);
                const __m128i zHalf = h ? _mm256_extracti128_si256(z, 1) : _mm256_castsi256_si128(z);
                const __m128i bitHalf = h ? _mm256_extracti128_si256(bit, 1) : _mm256_castsi256_si128(bit);
                const __m256i base = _mm256_load_si256(reinterpret_cast<const __m256i*>(words + 4 * h));
                const __m256i at = _mm256_add_epi64(base, _mm256_slli_epi64(_mm256_cvtepi32_epi64(zHalf), 3));
                const __m256i w =
                    _mm256_mask_i64gather_epi64(_mm256_setzero_si256(), static_cast<const long long*>(nullptr), at,
                                                _mm256_cvtepi32_epi64(onHalf), 1);
                const __m256i b = _mm256_slli_epi64(_mm256_srlv_epi64(w, _mm256_cvtepi32_epi64(bitHalf)), 63);
                set |= unsigned(_mm256_movemask_pd(_mm256_castsi256_pd(b))) << (4 * h);
            }
            return set;
        }
#endif
        unsigned set = 0;
        for (unsigned b = laneBits(mask); b; b &= b - 1) {
            const int i = __builtin_ctz(b);
            const int32_t r[3] = {rel[0][i], rel[1][i], rel[2][i]};
            set |= unsigned(grid.occupied(uint32_t(brick[i]), r)) << i;
        }
        return set;
    }

    /// voxelAtCrossing() per lane, for the lanes in `mask`: the voxel in
    /// [lo, hi] on this axis when the ray crosses another axis's face at
    /// tExit (`lower`: this axis is the lower one).  The same rounded guess
    /// and the same face-by-face corrections, the lanes correcting together
    /// until none moves, so the same voxel bit for bit.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints voxelsAtCrossing(int a, Ints mask, Floats tExit, Ints lower, Ints lo,
                                                                  Ints hi) const
    {
        const LaneAxis& x = ax[a];
        Ints g = __builtin_convertvector(floorLanes(x.o + x.d * tExit), Ints);
        g = g < lo ? lo : (g > hi ? hi : g);
        const Ints up = mask & x.up, down = mask & ~x.up;
        // Ascending rays: back while face g is not crossed, on while face g + 1 is.
        // (crossedBy, not a lambda: a lambda does not take the lanes' instruction set.)
        Ints m = up & (g > lo) & ~crossedBy(x, g, tExit, lower);
        for (; laneBits(m); m &= (g > lo) & ~crossedBy(x, g, tExit, lower)) g += m;
        m = up & (g < hi) & crossedBy(x, g + 1, tExit, lower);
        for (; laneBits(m); m &= (g < hi) & crossedBy(x, g + 1, tExit, lower)) g -= m;
        // Descending rays: on while face g + 1 is not crossed, back while face g is.
        m = down & (g < hi) & ~crossedBy(x, g + 1, tExit, lower);
        for (; laneBits(m); m &= (g < hi) & ~crossedBy(x, g + 1, tExit, lower)) g -= m;
        m = down & (g > lo) & crossedBy(x, g, tExit, lower);
        for (; laneBits(m); m &= (g > lo) & crossedBy(x, g, tExit, lower)) g += m;
        return g;
    }

    /// voxelAtCrossing()'s test per lane: whether the ray has crossed the
    /// axis's face `face` by tExit (at tExit exactly where `lower`).
    static VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints crossedBy(const LaneAxis& x, Ints face, Floats tExit,
                                                                  Ints lower)
    {
        const Floats tf = crossing(face, x.o, x.inv, x.flat); // (flat lanes never search)
        return (tf < tExit) | ((tf == tExit) & lower);
    }

    /// The lanes in `lanes`, each in an empty cell of log2 size `kind` (>=
    /// kCellStepLog2) of the table: crossBrickGridCell()'s step in lanes —
    /// cellExit() and neighbourVoxel() of the cell, lowest axis on ties —
    /// without a visit (an empty cell has no span).  Shadow rays leaving a
    /// model meet such cells at every third ray or so; one at a time they
    /// were a large part of a shadow ray's cost.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void crossEmptyCells(Ints lanes, Ints kind)
    {
        const Ints size = splat(1) << kind;
        Ints cell[3];
        Floats face[3];
        for (int a = 0; a < 3; ++a) {
            const Ints origin = splat(grid.cellOrigin[a]);
            cell[a] = ((p[a] - origin) & ~(size - 1)) + origin;
            face[a] = crossing(ax[a].up ? cell[a] + size : cell[a], ax[a].o, ax[a].inv, ax[a].flat);
        }
        Floats tExit;
        const Ints axis = firstExit(face, tExit);
        const Ints go = lanes & ~(tExit >= tEnd);
        live &= ~(lanes & ~go);
        Ints q[3];
        for (int a = 0; a < 3; ++a) {
            const Ints isExit = axis == a;
            const Ints across = ax[a].up ? cell[a] + size : cell[a] - 1;
            const Ints search = go & ~isExit & ~ax[a].flat;
            const Ints inside =
                laneBits(search) ? voxelsAtCrossing(a, search, tExit, axis > a, cell[a], cell[a] + size - 1) : p[a];
            q[a] = isExit ? across : (search ? inside : p[a]);
            live &= ~(go & isExit & ax[a].outside(q[a]));
        }
        const Ints moved = go & live;
        t = moved ? tExit : t;
        entered = moved ? axis : entered;
        for (int a = 0; a < 3; ++a) p[a] = moved ? q[a] : p[a];
    }

    /// One step of the cube DDA for the lanes in `lanes` (in an empty cube,
    /// or leaving a brick as one), as marchBrickGrid() takes it.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void crossCubes(Ints lanes)
    {
        Floats tNext;
        const Ints axis = firstExit(cubeExit, tNext);
        const Ints go = lanes & ~(tNext >= tEnd);
        live &= ~(lanes & ~go);
        t = go ? tNext : t;
        entered = go ? axis : entered;
        known &= ~go;
        for (int a = 0; a < 3; ++a) {
            const Ints on = go & (axis == a);
            cube[a] += on & ax[a].step;
            // The first voxel of the new cube on this axis.
            const Ints nearFace = ax[a].origin + cube[a] * kSide + (ax[a].up ? splat(0) : splat(kSide - 1));
            p[a] = on ? nearFace : p[a];
            live &= ~(on & ax[a].outside(p[a]));
            cubeExit[a] = on ? ax[a].cubeFace(cube[a]) : cubeExit[a];
        }
    }

    /// The lanes in `isBrick` entering a brick (its id in `value`, at
    /// `corner`), each through its brick's band (views/brick_band.h):
    /// bandInterval() and skipToBand() of marchBrickGrid() in lanes, the
    /// same operations in the same order.  A lane that misses the band
    /// inside the cube moves from `isBrick` to `emptyCube`; one that enters
    /// it later than t moves on to the voxel the DDA would be in there; each
    /// keeps in bandEnd where it leaves the band.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void enterBands(Ints& isBrick, Ints& emptyCube, Ints value,
                                                            const Ints corner[3])
    {
        // The bands' five floats per lane (BrickBand: u, lo, hi), lane by
        // lane: a step has few lanes entering a brick, and gathers of all
        // sixteen cost more than their loads (measured).
        Floats u[3] = {splat(0.0f), splat(0.0f), splat(0.0f)}, bandLo = splat(1.0f), bandHi = splat(-1.0f);
        for (unsigned b = laneBits(isBrick); b; b &= b - 1) {
            const int i = __builtin_ctz(b);
            const BrickBand& band = bands[uint32_t(value[i])];
            for (int a = 0; a < 3; ++a) setLane(u[a], i, band.u[a]);
            setLane(bandLo, i, band.lo);
            setLane(bandHi, i, band.hi);
        }
        const Ints has = isBrick & (bandLo <= bandHi);
        bandEnd = isBrick ? splat(FLT_MAX) : bandEnd;
        if (!laneBits(has)) return;
        // bandInterval().
        Floats s0 = splat(0.0f), sd = splat(0.0f);
        for (int a = 0; a < 3; ++a) {
            const Floats c = __builtin_convertvector(corner[a], Floats) + 4.0f;
            s0 = a == 0 ? u[a] * (ax[a].o - c) : s0 + u[a] * (ax[a].o - c);
            sd = a == 0 ? u[a] * ax[a].d : sd + u[a] * ax[a].d;
        }
        const Floats margin =
            0.01f + 1e-6f * (((absLanes(ax[0].o) + absLanes(ax[1].o)) + absLanes(ax[2].o)) + absLanes(tEnd));
        const Floats lo = bandLo - margin, hi = bandHi + margin;
        const Ints parallel = absLanes(sd) < 1e-20f;
        const Floats inv = splat(1.0f) / (parallel ? splat(1.0f) : sd);
        const Floats ta = (lo - s0) * inv, tb = (hi - s0) * inv;
        Floats t0 = ta < tb ? ta : tb, t1 = ta < tb ? tb : ta;
        t0 = parallel ? splat(-FLT_MAX) : t0;
        t1 = parallel ? splat(FLT_MAX) : t1;
        const Ints outsideParallel = parallel & ((s0 < lo) | (s0 > hi));
        Floats cubeNext;
        firstExit(cubeExit, cubeNext);
        const Ints miss = has & (outsideParallel | (t1 < t) | (t0 >= cubeNext) | (t0 >= tEnd));
        isBrick &= ~miss;
        emptyCube |= miss;
        bandEnd = (isBrick & has) ? t1 : bandEnd;
        // skipToBand().
        const Ints jump = isBrick & has & (t0 > t);
        if (!laneBits(jump)) return;
        Ints q[3];
        Floats tEntry = splat(-FLT_MAX);
        Ints axis = splat(-1), moved = splat(0);
        for (int a = 0; a < 3; ++a) {
            const Ints search = jump & ~ax[a].flat;
            q[a] = p[a];
            if (!laneBits(search)) continue;
            const Ints from = ax[a].up ? p[a] : corner[a], to = ax[a].up ? corner[a] + (kSide - 1) : p[a];
            const Ints g = voxelsAtCrossing(a, search, t0, splat(-1), from, to);
            q[a] = search ? g : p[a];
            const Ints on = search & (q[a] != p[a]);
            const Floats near = crossing(q[a] + 1 + ax[a].up, ax[a].o, ax[a].inv, ax[a].flat);
            const Ints later = on & (near >= tEntry);
            tEntry = later ? near : tEntry;
            axis = later ? splat(a) : axis;
            moved |= on;
        }
        Ints left = splat(0);
        for (int a = 0; a < 3; ++a) left |= moved & ax[a].outside(q[a]);
        live &= ~left;
        isBrick &= ~left;
        moved &= ~left;
        t = moved ? tEntry : t;
        entered = moved ? axis : entered;
        for (int a = 0; a < 3; ++a) {
            p[a] = moved ? q[a] : p[a];
            voxelExit[a] = moved ? ax[a].voxelFace(q[a]) : voxelExit[a];
        }
    }

    /// Lane i's voxel as the one-voxel span [t, t1] the scalar walk reports.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Span spanOf(int i, float t1, const Ints rel[3]) const
    {
        const int32_t r[3] = {rel[0][i], rel[1][i], rel[2][i]};
        return Span{t[i], t1, Rgba8(grid.colour(uint32_t(brick[i]), r)), int8_t(entered[i]),
                    Coord(p[0][i], p[1][i], p[2][i])};
    }

    /// SurfaceHitVisitor's answer for the lanes in `set` (each on an occupied
    /// voxel of its brick, until tNext), its slab test in lanes: the voxel's
    /// normal entry per lane (through the frame's brick table, one load by
    /// the lane's brick id, else the visitor's lookup through its cursor), then
    /// octahedronPoint(), decodeContour() and meetsSlab() for all the lanes'
    /// voxels at once — the same
    /// operations in the same order, so the same answers.  A lane whose ray
    /// misses its voxel's slab passes it over (the visitor counts it) and
    /// walks on; the others take their voxel.  Returns the lanes that took
    /// one.  A brick's voxel is a span of one voxel, so the visitor's cell
    /// walk never runs here.  Measured against the scalar visitor per occupied
    /// voxel (a colour read and a span even for the voxels passed over, the
    /// decode and two dot products one at a time): 1-2% off a bunny frame with
    /// stored normals, 6% off one with shadows.  Since the bricks' bands
    /// (views/brick_band.h) the walks pass over few voxels (bunny at 512^3,
    /// 1080p: 0.50 steps per ray, 0.32 of them with the contour test off,
    /// against 1.59 before the bands and 1.09 with face normals); what stored
    /// normals still add is those passes, the silhouettes' walks inside the
    /// bands, the lookups and the decoded normals' shading (docs/BENCHMARKS.md).
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE unsigned meetSurfaces(unsigned set, Floats tNext, const Ints rel[3])
    {
        const Floats t1 = tNext < tEnd ? tNext : tEnd;
        Ints entry = splat(0);
        unsigned withNormal = 0;
        for (unsigned b = set; b; b &= b - 1) {
            const int i = __builtin_ctz(b);
            if (!(t1[i] >= t[i])) {
                set &= ~(1u << i);
                continue;
            }
            uint32_t e = 0;
            const Coord voxel(p[0][i], p[1][i], p[2][i]);
            bool found;
            if (normalBricks.enabled()) {
                const uint32_t nb = normalBricks.normalBrickOf[uint32_t(brick[i])];
                found = nb != BrickNormalsView::kNone && normals->entryIn(*normals->brickAt(nb), voxel, e);
            } else {
                found = visitor[i]->lookup(voxel, e);
            }
            if (found) {
                withNormal |= 1u << i;
                setLane(entry, i, int32_t(e));
            }
        }
        const Ints contour = (entry >> 16) & splat(0xFFFF);
        const Ints tested = lanesOf(withNormal) & (contour != splat(int32_t(kNoContour)));
        unsigned passes = 0;
        if (laneBits(tested)) {
            Floats m[3];
            octahedronLanes(entry & splat(0xFFFF), m);
            // decodeContour().
            const float slack = 2e-3f;
            const Floats lo = (__builtin_convertvector(contour & splat(0xFF), Floats) * (1.0f / 255.0f) - 0.5f) - slack;
            const Floats hi = (__builtin_convertvector(contour >> 8, Floats) * (1.0f / 255.0f) - 0.5f) + slack;
            // meetsSlab(): m . (ray.at(t) - centre) at both ends against [lo, hi].
            Floats d0 = splat(0.0f), d1 = splat(0.0f);
            for (int a = 0; a < 3; ++a) {
                const Floats centre = __builtin_convertvector(p[a], Floats) + 0.5f;
                const Floats x0 = (ax[a].o + ax[a].d * t) - centre, x1 = (ax[a].o + ax[a].d * t1) - centre;
                d0 = a == 0 ? m[a] * x0 : d0 + m[a] * x0;
                d1 = a == 0 ? m[a] * x1 : d1 + m[a] * x1;
            }
            const Ints misses = ((d0 < lo) & (d1 < lo)) | ((d0 > hi) & (d1 > hi));
            passes = laneBits(tested & misses);
        }
        for (unsigned b = set; b; b &= b - 1) {
            const int i = __builtin_ctz(b);
            if (passes & (1u << i)) {
                ++visitor[i]->passed;
                continue;
            }
            const Span s = spanOf(i, t1[i], rel);
            visitor[i]->take(s, s.voxel, s.t0, s.enteredAxis, (withNormal >> i) & 1u, uint32_t(entry[i]));
        }
        return set & ~passes;
    }

    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void step()
    {
        if (laneBits(fresh)) {
            // The new lanes' cubes and exits, as marchBrickGrid() starts.
            for (int a = 0; a < 3; ++a) {
                cube[a] = fresh ? ax[a].cubeOf(p[a]) : cube[a];
                cubeExit[a] = fresh ? ax[a].cubeFace(cube[a]) : cubeExit[a];
                voxelExit[a] = fresh ? ax[a].voxelFace(p[a]) : voxelExit[a];
            }
            inBrick &= ~fresh;
            known |= fresh;
            count = fresh ? splat(0) : count;
            live |= fresh;
            fresh = splat(0);
        }
        live &= count < limit;
        if (!laneBits(live)) return;
        count -= live; // one step for every lane still walking
        Ints corner[3];
        for (int a = 0; a < 3; ++a) corner[a] = ax[a].origin + cube[a] * kSide;

        // Lanes at the level of cubes: look the cube up.
        Ints atCube = live & ~inBrick;
        if (laneBits(atCube)) {
            const Ints outside = (cube[0] < 0) | (cube[1] < 0) | (cube[2] < 0) | (cube[0] >= grid.dims[0]) |
                                 (cube[1] >= grid.dims[1]) | (cube[2] >= grid.dims[2]);
            live &= ~(atCube & outside); // outside the table: only by rounding at its faces
            atCube &= ~outside;
            Ints kind = splat(0), value = splat(0);
            lookUpCubes(atCube, kind, value);
            Ints isBrick = atCube & (kind == kBrickCube);
            const Ints cellStep = atCube & ~isBrick & ((kind >= kCellStepLog2) | (value != 0));
            Ints emptyCube = atCube & ~isBrick & ~cellStep;

            // Entered by the cube DDA and something is here: the voxel on the other axes.
            const Ints find = ~known & (isBrick | cellStep);
            if (laneBits(find)) {
                // voxelOnEnteringCube() in lanes: on each axis but the entered
                // one, the cube's voxel at the entry time.
                for (int a = 0; a < 3; ++a) {
                    const Ints search = find & (entered != a) & ~ax[a].flat;
                    if (laneBits(search))
                        p[a] = search ? voxelsAtCrossing(a, search, t, entered > a, corner[a], corner[a] + (kSide - 1))
                                      : p[a];
                }
                for (int a = 0; a < 3; ++a) voxelExit[a] = find ? ax[a].voxelFace(p[a]) : voxelExit[a];
                known |= find;
            }
            // Contour walks: bricks whose band the ray misses are crossed as
            // empty cubes, the others entered where the ray enters the band.
            if (bands && laneBits(isBrick)) enterBands(isBrick, emptyCube, value, corner);
            inBrick |= isBrick;
            brick = isBrick ? value : brick;
#if VDBVOX_PACKET_AVX2 || VDBVOX_PACKET_AVX512
            if constexpr (HasBrickWords<Grid>::value) {
                for (unsigned b = laneBits(isBrick); b; b &= b - 1) {
                    const int i = __builtin_ctz(b);
                    words[i] = int64_t(reinterpret_cast<uintptr_t>(grid.brickWords(uint32_t(value[i]))));
                }
            }
#endif

            // Large empty cells in lanes; uniform ones by the scalar cell step
            // (their span is visited), per lane.
            if (const unsigned cb = laneBits(cellStep)) {
                const Ints emptyCell = cellStep & ((value & splat(0xff)) == 0);
                if (laneBits(emptyCell)) crossEmptyCells(emptyCell, kind);
                for (unsigned b = cb & ~laneBits(emptyCell); b; b &= b - 1) {
                    const int i = __builtin_ctz(b);
                    int32_t q[3] = {p[0][i], p[1][i], p[2][i]};
                    float ti = t[i];
                    int8_t axis = int8_t(entered[i]);
                    if (!crossBrickGridCell(boxed[i], grid, uint8_t(kind[i]), uint32_t(value[i]), tEnd[i], q, ti, axis,
                                            *visitor[i])) {
                        setLane(live, i, 0);
                        continue;
                    }
                    for (int a = 0; a < 3; ++a) setLane(p[a], i, q[a]);
                    setLane(t, i, ti);
                    setLane(entered, i, axis);
                }
                const Ints moved = cellStep & live;
                for (int a = 0; a < 3; ++a) {
                    cube[a] = moved ? ax[a].cubeOf(p[a]) : cube[a];
                    cubeExit[a] = moved ? ax[a].cubeFace(cube[a]) : cubeExit[a];
                    voxelExit[a] = moved ? ax[a].voxelFace(p[a]) : voxelExit[a];
                }
            }

            // Empty cubes: one step of the cube DDA.
            if (laneBits(emptyCube)) crossCubes(emptyCube);
        }

        // Lanes inside a brick (those that just entered one too): one voxel;
        // those past their brick's band leave it as an empty cube.
        Ints atBrick = live & inBrick;
        if (bands) {
            const Ints past = atBrick & (t > bandEnd);
            if (laneBits(past)) {
                inBrick &= ~past;
                atBrick &= ~past;
                crossCubes(past);
            }
        }
        if (!laneBits(atBrick)) return;
        Floats tNext;
        const Ints axis = firstExit(voxelExit, tNext);
        Ints rel[3];
        for (int a = 0; a < 3; ++a) rel[a] = p[a] - corner[a];
        // The bit tests without a branch (which voxels are set is what the
        // scalar walk mispredicts); only the lanes that hit one go on.
        const unsigned set = occupiedLanes(atBrick, rel);
        unsigned stopped = 0;
        if constexpr (std::is_same_v<Visitor, detail::SurfaceHitVisitor>) stopped = meetSurfaces(set, tNext, rel);
        else
            for (unsigned b = set; b; b &= b - 1) {
                const int i = __builtin_ctz(b);
                const float t1 = tNext[i] < tEnd[i] ? tNext[i] : tEnd[i];
                if (!(t1 >= t[i])) continue;
                if (!(*visitor[i])(spanOf(i, t1, rel))) stopped |= 1u << i;
            }
        live &= ~lanesOf(stopped);
        atBrick &= live;
        live &= ~(atBrick & (tNext >= tEnd));
        atBrick &= live;
        t = atBrick ? tNext : t;
        entered = atBrick ? axis : entered;
        for (int a = 0; a < 3; ++a) {
            Ints on = atBrick & (axis == a);
            p[a] += on & ax[a].step;
            live &= ~(on & ax[a].outside(p[a]));
            on &= live;
            voxelExit[a] = on ? ax[a].voxelFace(p[a]) : voxelExit[a];
            // Into the next cube, the voxel state still exact.
            const Ints leave = on & ((p[a] < corner[a]) | (p[a] >= corner[a] + kSide));
            cube[a] += leave & ax[a].step;
            cubeExit[a] = leave ? ax[a].cubeFace(cube[a]) : cubeExit[a];
            inBrick &= ~leave;
        }
    }
};

/// Streams rays through the walk's lanes until `ready` has none left:
/// ready(i, boxed, visitor) readies lane i's next ray (clipped into `boxed`,
/// its visitor) or says there is none; ended(i, steps) takes the walk a lane
/// has finished, before the lane asks for its next ray.  (The lanes are
/// loaded here: a lambda does not take the lanes' instruction set.)
template <class Walk, class Ready, class Ended>
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void streamThroughLanes(Walk& walk, Ready&& ready, Ended&& ended)
{
    unsigned running = 0;
    BoxedRay boxed;
    typename Walk::VisitorType* visitor = nullptr;
    for (int i = 0; i < kLanes; ++i)
        if (ready(i, boxed, visitor)) {
            walk.load(i, boxed, visitor);
            running |= 1u << i;
        }
    while (running) {
        walk.step();
        for (unsigned b = running & ~laneBits(walk.live); b; b &= b - 1) {
            const int i = __builtin_ctz(b);
            ended(i, uint32_t(walk.count[i]));
            if (ready(i, boxed, visitor)) walk.load(i, boxed, visitor);
            else running &= ~(1u << i);
        }
    }
}

/// The primary rays of up to kLanes pixels of a frame with a
/// start-depth map, prepared together: per pixel what the scalar path's
/// detail::primaryRay() (ray, marchStart) and BoxedRay::clip() (the march box,
/// the entry voxel) give, in lanes — the same operations in the same order on
/// the same floats (glm::normalize's dot, square root and division; the slab
/// tests' selects; floorf), so the same rays bit for bit.  The rare ray whose
/// block start does not clear the bounds' entry takes the skip grid's scalar
/// jump (marchStart) in its lane.  Measured: the per-ray set-up was a fifth of
/// a first-hit frame's time one ray at a time.
struct PixelRays {
    int n = 0;    ///< pixels in the batch
    int next = 0; ///< the next one a lane takes
    int x[kLanes], y[kLanes];
    float start[kLanes], clearAfter[kLanes]; ///< StartDepthMap::at / farAt
    Ray ray[kLanes];
    BoxedRay boxed[kLanes];
    uint32_t steps[kLanes]; ///< the skip grid's jumps
    bool walks[kLanes];     ///< the ray meets the march box
};

/// clipRayToBox() in lanes: [t0, t1] narrowed to the box; the returned mask
/// is set where the ray misses it.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Ints clipLanesToBox(const Floats origin[3], const Floats dir[3], const Vec3& lo,
                                                            const Vec3& hi, Floats& t0, Floats& t1)
{
    Ints miss = splat(0);
    for (int a = 0; a < 3; ++a) {
        const Floats o = origin[a];
        const float l = axisOf(lo, a), h = axisOf(hi, a);
        const Ints flat = dir[a] == 0.0f;
        miss |= flat & ((o < l) | (o > h)); // parallel to the slab and outside it
        const Floats inv = splat(1.0f) / dir[a];
        Floats tn = (splat(l) - o) * inv, tf = (splat(h) - o) * inv;
        const Ints swap = tn > tf;
        const Floats near = swap ? tf : tn, far = swap ? tn : tf;
        // A lane that has missed keeps going here; its figures are not read.
        t0 = flat ? t0 : (near > t0 ? near : t0);
        t1 = flat ? t1 : (far < t1 ? far : t1);
        miss |= ~flat & (t0 > t1);
    }
    return miss;
}

/// BoxedRay::clip() per lane, for rays of their own origins from tmin to
/// tmax: `miss` where the ray misses the box, else [t, tEnd] inside it, the
/// inverse direction, and boxEntryVoxel()'s voxel p and entered axis.
struct LaneBoxEntry {
    Floats t, tEnd, inv[3];
    Ints p[3], entered, miss;

    /// Lane i's ray (origin o, direction d) as the BoxedRay its clip() gives.
    VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE BoxedRay boxed(int i, const Floats o[3], const Floats d[3],
                                                           const CoordBBox& active) const
    {
        BoxedRay b;
        for (int a = 0; a < 3; ++a) {
            b.o[a] = o[a][i];
            b.d[a] = d[a][i];
            b.inv[a] = inv[a][i];
            b.amin[a] = active.min[a];
            b.amax[a] = active.max[a];
            b.p[a] = p[a][i];
        }
        b.t = t[i];
        b.tEnd = tEnd[i];
        b.enteredAxis = int8_t(entered[i]);
        return b;
    }
};
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE LaneBoxEntry enterBoxLanes(const Floats o[3], const Floats dir[3], Floats tmin,
                                                                   Floats tmax, const CoordBBox& active)
{
    LaneBoxEntry e;
    Vec3 lo, hi;
    indexBoxCorners(active, lo, hi);
    e.t = tmin;
    e.tEnd = tmax;
    e.miss = clipLanesToBox(o, dir, lo, hi, e.t, e.tEnd);
    Floats best = splat(-FLT_MAX);
    e.entered = splat(-1);
    for (int a = 0; a < 3; ++a) {
        const Ints flat = dir[a] == 0.0f;
        e.inv[a] = flat ? splat(0.0f) : splat(1.0f) / dir[a];
        const Ints q = __builtin_convertvector(floorLanes(o[a] + dir[a] * e.t), Ints);
        const Ints amin = splat(int32_t(active.min[a])), amax = splat(int32_t(active.max[a]));
        e.p[a] = q < amin ? amin : (q > amax ? amax : q);
        const Floats face =
            dir[a] > 0.0f ? __builtin_convertvector(amin, Floats) : __builtin_convertvector(amax + 1, Floats);
        const Floats entry = (face - o[a]) * e.inv[a];
        const Ints better = ~flat & (entry > best);
        best = better ? entry : best;
        e.entered = better ? splat(a) : e.entered;
    }
    e.entered = best < tmin ? splat(-1) : e.entered;
    return e;
}

/// Fills r.ray, r.boxed, r.steps and r.walks for r's pixels (see PixelRays).
template <class View>
VDBVOX_PACKET_TARGET void preparePixelRays(const View& view, const FrameParams& fp, PixelRays& r)
{
    const RayGenerator& g = fp.rays;
    Floats fx, fy, start, clearAfter;
    for (int i = 0; i < kLanes; ++i) {
        const int k = i < r.n ? i : 0; // spare lanes repeat the first pixel
        fx[i] = float(r.x[k]) + 0.5f;
        fy[i] = float(r.y[k]) + 0.5f;
        start[i] = r.start[k];
        clearAfter[i] = r.clearAfter[k];
    }
    // RayGenerator::ray(): v = corner + du (x + 1/2) + dv (y + 1/2); from
    // the eye along v normalised, or (orthographic) from the eye plus v
    // along the forward direction normalised, the same for every ray.
    Floats v[3], dir[3], eye[3];
    for (int a = 0; a < 3; ++a)
        v[a] = (splat(axisOf(g.corner, a)) + splat(axisOf(g.du, a)) * fx) + splat(axisOf(g.dv, a)) * fy;
    if (g.orthographic) {
        const Vec3 forward = glm::normalize(g.forward);
        for (int a = 0; a < 3; ++a) {
            eye[a] = splat(axisOf(g.origin, a)) + v[a];
            dir[a] = splat(axisOf(forward, a));
        }
    } else {
        const Floats scale = splat(1.0f) / sqrtLanes((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
        for (int a = 0; a < 3; ++a) {
            eye[a] = splat(axisOf(g.origin, a));
            dir[a] = v[a] * scale;
        }
    }

    // marchStart(): the block's start where it lies past the bounds' entry.
    Vec3 lo, hi;
    indexBoxCorners(view.bounds(), lo, hi);
    Floats t0 = splat(0.0f), t1 = splat(FLT_MAX);
    const Ints missesBounds = clipLanesToBox(eye, dir, lo, hi, t0, t1);
    const Ints cleared = ~missesBounds & (start > t0);
    Floats tmin = cleared ? start : splat(0.0f);
    for (int i = 0; i < r.n; ++i) {
        Ray& ray = r.ray[i];
        ray.origin = Vec3(eye[0][i], eye[1][i], eye[2][i]);
        ray.dir = Vec3(dir[0][i], dir[1][i], dir[2][i]);
        ray.tmin = 0.0f;
        ray.tmax = FLT_MAX;
        r.steps[i] = 0;
        if (!missesBounds[i] && !cleared[i]) {
            const float t = fp.skip.skip(ray, t0[i], t1[i], r.steps[i]);
            tmin[i] = r.steps[i] != 0 ? t : 0.0f;
        }
        ray.tmin = tmin[i];
        if (clearAfter[i] < ray.tmax) ray.tmax = clearAfter[i];
    }
    const Floats tmax = clearAfter < FLT_MAX ? clearAfter : splat(FLT_MAX);

    // BoxedRay::clip() against the march box, and boxEntryVoxel().
    const CoordBBox& active = view.marchBounds();
    if (active.empty()) {
        for (int i = 0; i < r.n; ++i) r.walks[i] = false;
        return;
    }
    const LaneBoxEntry e = enterBoxLanes(eye, dir, tmin, tmax, active);
    for (int i = 0; i < r.n; ++i) {
        r.walks[i] = !e.miss[i];
        if (!r.walks[i]) continue;
        r.boxed[i] = e.boxed(i, eye, dir, active);
    }
}

/// First hits of a frame without shadows or gradient normals, waiting for
/// their colour: shadeHits() lights kLanes of them at once with what
/// SurfaceShader does for one (voxelEntry's face, cubeFaceNormal or the
/// stored normal decoded as SurfaceShader decodes it, each light's
/// PointLight::lambert, albedo x light) — the same operations in the same
/// order, their early outs as selects, so the same colours.  Measured: the
/// scalar shading was about a sixth of a first-hit frame where most pixels
/// hit (the armadillo's orbit views: a square root and four divisions per
/// light and pixel, each waiting on the last).
struct PendingHits {
    int n = 0;
    size_t at[kLanes];
    Ray ray[kLanes];
    Coord voxel[kLanes];
    Vec3 albedo[kLanes];
    bool stored[kLanes];   ///< shaded by the voxel's stored normal, not its entry face
    uint16_t code[kLanes]; ///< that normal's octahedral code
};

/// SurfaceShader's hit point per lane: voxelEntry() (the latest face
/// crossing of the hit voxel's box after tEntry), Ray::at there, and
/// cubeFaceNormal() (the entered face's outward normal, or -dir).
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void enterVoxelLanes(const Floats o[3], const Floats d[3],
                                                             const Floats voxel[3], Floats tEntry, Floats p[3],
                                                             Floats face[3])
{
    Ints axis = splat(-1);
    for (int a = 0; a < 3; ++a) {
        const Floats near = d[a] > 0.0f ? voxel[a] : voxel[a] + 1.0f;
        const Floats t = (near - o[a]) / d[a];
        const Ints later = (d[a] != 0.0f) & (t > tEntry);
        tEntry = later ? t : tEntry;
        axis = later ? splat(a) : axis;
    }
    for (int a = 0; a < 3; ++a) {
        p[a] = o[a] + d[a] * tEntry;
        const Floats facing = d[a] > 0.0f ? splat(-1.0f) : splat(1.0f);
        face[a] = axis < 0 ? -d[a] : (axis == a ? facing : splat(0.0f));
    }
}

/// PointLight::lambert() per lane: the light's weight at points p of normal
/// n (0 where it does not light them), the unit direction towards it and
/// its distance — the same operations in the same order, the early outs as
/// selects.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats lambertLanes(const PointLight& L, const Floats p[3], const Floats n[3],
                                                            Floats toLight[3], Floats& distance)
{
    for (int a = 0; a < 3; ++a) toLight[a] = splat(axisOf(L.position, a)) - p[a];
    distance = sqrtLanes((toLight[0] * toLight[0] + toLight[1] * toLight[1]) + toLight[2] * toLight[2]);
    for (int a = 0; a < 3; ++a) toLight[a] = toLight[a] / distance;
    const Floats ndotl = (n[0] * toLight[0] + n[1] * toLight[1]) + n[2] * toLight[2];
    Floats f = splat(1.0f);
    if (!(L.radius <= 0.0f)) {
        const Floats rest = splat(1.0f) - distance / L.radius;
        f = rest > 0.0f ? rest * rest : splat(0.0f);
    }
    Floats weight = f > 0.0f ? (L.intensity * f) * ndotl : splat(0.0f);
    weight = ndotl <= 0.0f ? splat(0.0f) : weight;
    return distance <= 0.0f ? splat(0.0f) : weight;
}

/// Lights and writes the pending hits (see PendingHits), then empties them.
VDBVOX_PACKET_TARGET inline void shadeHits(const FrameParams& fp, PendingHits& h, Vec4* pixels)
{
    Floats o[3], d[3], voxel[3], tEntry;
    Ints isStored, code;
    for (int i = 0; i < kLanes; ++i) {
        const int k = i < h.n ? i : 0; // spare lanes repeat the first hit
        for (int a = 0; a < 3; ++a) {
            o[a][i] = axisOf(h.ray[k].origin, a);
            d[a][i] = axisOf(h.ray[k].dir, a);
            voxel[a][i] = float(h.voxel[k][a]);
        }
        tEntry[i] = h.ray[k].tmin;
        isStored[i] = h.stored[k] ? -1 : 0;
        code[i] = h.code[k];
    }
    Floats p[3], n[3], stored[3];
    enterVoxelLanes(o, d, voxel, tEntry, p, n);
    if (laneBits(isStored)) {
        decodeNormalLanes(code, d, stored);
        for (int a = 0; a < 3; ++a) n[a] = isStored ? stored[a] : n[a];
    }
    Floats light[3] = {splat(fp.ambient.x), splat(fp.ambient.y), splat(fp.ambient.z)};
    for (int l = 0; l < fp.lightCount; ++l) {
        const PointLight& L = fp.lights[l];
        Floats toLight[3], distance;
        const Floats weight = lambertLanes(L, p, n, toLight, distance);
        const Ints lit = ~(weight <= 0.0f);
        for (int a = 0; a < 3; ++a) {
            const Floats added = light[a] + splat(axisOf(L.colour, a)) * weight;
            light[a] = lit ? added : light[a];
        }
    }
    for (int i = 0; i < h.n; ++i)
        pixels[h.at[i]] =
            Vec4(h.albedo[i].x * light[0][i], h.albedo[i].y * light[1][i], h.albedo[i].z * light[2][i], 1.0f);
    h.n = 0;
}

/// A visitor for the ray, built in place (SurfaceHitVisitor holds references).
template <class Visitor>
Visitor* visitorAt(void* at, const Ray& ray, const FrameParams& fp, NormalCursor& cursor)
{
    if constexpr (std::is_same_v<Visitor, detail::SurfaceHitVisitor>)
        return new (at) Visitor(ray, fp.normals, cursor, fp.brickBands);
    else return new (at) Visitor();
}

/// The voxels a walk passed over by their contours (SurfaceHitVisitor), which
/// count as steps.
template <class Visitor>
uint32_t passedBy(const Visitor& v)
{
    if constexpr (std::is_same_v<Visitor, detail::SurfaceHitVisitor>) return v.passed;
    else return 0;
}

/// First hits of a frame with shadows or gradient normals, waiting for their
/// light: a tile's hits in rounds of up to kRound, structure of arrays so
/// that kLanes of them load as vectors.  lightDeferredHits() then does what
/// SurfaceShader does for each one — its hit point and normals, and per
/// light the Lambert weight, the shadow ray of nextShadowRay() (its start,
/// the light's clearance, the walk's box entry of BoxedRay::clip()) —
/// kLanes at a time, walks the light's shadow rays through the lanes, and
/// adds the lights in their order as shadowAnswer() does: the same
/// operations in the same order, so the same colours and step counts.  (The
/// gradient normal itself is the scalar one, taken as the hit's walk ends.)
/// Measured one hit at a time between the walk's steps (bunny 1080p, 2
/// threads, AVX-512, interleaved in one process): the scalar shading cost
/// ~3.5 ms, the shadow-ray start and light clearance ~7 ms, the box entry
/// ~3 ms, the walk of the shadow rays ~12 ms of a 60 ms frame; in rounds the
/// whole shadow pass takes ~12 ms.
struct DeferredHits {
    /// Hits per round: a 16 x 16 tile's at most.  The lanes still walking when
    /// a round fills add up to kLanes more.
    static constexpr int kRound = 256;
    static constexpr int kCapacity = kRound + kLanes;
    static_assert(kMaxLights <= 8, "light bits are a byte per hit");
    int n = 0;
    // Filled as the primary rays end.
    alignas(64) float origin[3][kCapacity];
    alignas(64) float dir[3][kCapacity];
    alignas(64) float tmin[kCapacity];
    alignas(64) float voxel[3][kCapacity];  ///< the hit voxel's corner, as floats
    alignas(64) float normal[3][kCapacity]; ///< the gradient normal (given only); then the shading normal
    alignas(64) int32_t code[kCapacity];    ///< the stored normal's octahedral code (coded only)
    alignas(64) int32_t start[kCapacity];   ///< SurfaceShader::ShadowStart
    alignas(64) int32_t given[kCapacity];   ///< all ones where shaded by `normal` as given
    alignas(64) int32_t coded[kCapacity];   ///< all ones where shaded by the stored normal of `code`
    float albedo[3][kCapacity];
    size_t at[kCapacity];
    uint32_t steps[kCapacity];
    // From the hits (lightDeferredHits): where the ray enters the voxel, its face's normal.
    alignas(64) float p[3][kCapacity];
    alignas(64) float face[3][kCapacity];
    // Per light: its Lambert weight, whether it adds without a ray (lit) or
    // has a shadow ray out (rayed), and that ray's answer.
    alignas(64) float weight[kMaxLights][kCapacity];
    uint8_t lit[kCapacity], rayed[kCapacity], occluded[kCapacity];
};

/// One light's shadow rays of a round, ready for the lanes.
struct ShadowRays {
    int n = 0;
    Ray ray[DeferredHits::kCapacity];
    BoxedRay boxed[DeferredHits::kCapacity];
    uint16_t hit[DeferredHits::kCapacity];
};

/// kLanes consecutive values of `from` from index k (the arrays have room).
template <class V, class T>
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE V lanesAt(const T* from, int k)
{
    V v;
    std::memcpy(&v, from + k, sizeof v);
    return v;
}
template <class V, class T>
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void storeLanes(T* to, int k, V v)
{
    std::memcpy(to + k, &v, sizeof v);
}

/// LightClearanceView::clearance() per lane, for the lanes in `mask`.
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE Floats clearanceLanes(const LightClearanceView& c, const Floats q[3], Ints mask)
{
    if (!c.depth) return splat(0.0f);
    const PixelProjection<float>& pr = c.projection;
    Floats rel[3];
    for (int a = 0; a < 3; ++a) rel[a] = q[a] - splat(axisOf(pr.origin, a));
    const Floats s = ((rel[0] * pr.normal.x + rel[1] * pr.normal.y) + rel[2] * pr.normal.z) * pr.invCornerDotNormal;
    Ints ok = mask & (s > 1e-9f);
    const Floats invS = splat(1.0f) / s;
    Floats qq[3];
    for (int a = 0; a < 3; ++a) qq[a] = rel[a] * invS - splat(axisOf(pr.corner, a));
    const Floats A = (qq[0] * pr.du.x + qq[1] * pr.du.y) + qq[2] * pr.du.z;
    const Floats B = (qq[0] * pr.dv.x + qq[1] * pr.dv.y) + qq[2] * pr.dv.z;
    const Floats x = (pr.g11 * A - pr.g01 * B) * pr.invDet - 0.5f;
    const Floats y = (pr.g00 * B - pr.g01 * A) * pr.invDet - 0.5f;
    ok &= (x > -0.5f) & (y > -0.5f) & (x < float(c.width) - 0.5f) & (y < float(c.height) - 0.5f);
    const Ints bx = __builtin_convertvector(floorLanes(x + 0.5f), Ints) >> c.log2Block;
    const Ints by = __builtin_convertvector(floorLanes(y + 0.5f), Ints) >> c.log2Block;
    // LightClearanceView::indexOf() for blocks at or right of 0.
    constexpr int32_t kTile = LightClearanceView::kTile;
    const Ints index = ((by / kTile) * c.tilesX + bx / kTile) * (kTile * kTile) + (by % kTile) * kTile + bx % kTile;
    alignas(64) float clear[kLanes] = {};
    for (unsigned b = laneBits(ok); b; b &= b - 1) {
        const int i = __builtin_ctz(b);
        clear[i] = c.depth[index[i]];
    }
    return lanesAt<Floats>(clear, 0);
}

/// The hit points and normals of the round's hits (SurfaceShader's
/// constructor): voxelEntry()'s face, Ray::at, cubeFaceNormal(), and the
/// shading normal — the stored one decoded, the given gradient, or the face's.
VDBVOX_PACKET_TARGET inline void enterDeferredHits(DeferredHits& h)
{
    for (int k = 0; k < h.n; k += kLanes) {
        Floats o[3], d[3], voxel[3], p[3], face[3];
        for (int a = 0; a < 3; ++a) {
            o[a] = lanesAt<Floats>(h.origin[a], k);
            d[a] = lanesAt<Floats>(h.dir[a], k);
            voxel[a] = lanesAt<Floats>(h.voxel[a], k);
        }
        enterVoxelLanes(o, d, voxel, lanesAt<Floats>(h.tmin, k), p, face);
        const Ints given = lanesAt<Ints>(h.given, k), coded = lanesAt<Ints>(h.coded, k);
        Floats stored[3] = {face[0], face[1], face[2]};
        if (laneBits(coded)) decodeNormalLanes(lanesAt<Ints>(h.code, k), d, stored);
        for (int a = 0; a < 3; ++a) {
            storeLanes(h.p[a], k, p[a]);
            storeLanes(h.face[a], k, face[a]);
            const Floats n = coded ? stored[a] : face[a];
            storeLanes(h.normal[a], k, given ? lanesAt<Floats>(h.normal[a], k) : n);
        }
    }
}

/// Light `l`'s Lambert weight for the round's hits, and the shadow rays of
/// those it lights (SurfaceShader::nextShadowRay(), kLanes at a time) into
/// `rays`; a hit whose ray is not needed or misses the box is lit at once.
template <class View>
VDBVOX_PACKET_TARGET inline void prepareShadowRays(const View& view, const FrameParams& fp, int l, DeferredHits& h,
                                                   ShadowRays& rays)
{
    const PointLight& L = fp.lights[l];
    const CoordBBox& active = view.marchBounds();
    rays.n = 0;
    for (int k = 0; k < h.n; k += kLanes) {
        const int count = h.n - k < kLanes ? h.n - k : kLanes;
        const Ints real = lanesOf((1u << count) - 1u);
        Floats p[3], n[3], face[3], toLight[3];
        for (int a = 0; a < 3; ++a) {
            p[a] = lanesAt<Floats>(h.p[a], k);
            n[a] = lanesAt<Floats>(h.normal[a], k);
            face[a] = lanesAt<Floats>(h.face[a], k);
        }
        Floats distance;
        const Floats weight = lambertLanes(L, p, n, toLight, distance);
        storeLanes(h.weight[l], k, weight);
        const Ints lit = real & ~(weight <= 0.0f);
        if (!fp.shadows) {
            for (unsigned b = laneBits(lit); b; b &= b - 1) h.lit[k + __builtin_ctz(b)] |= uint8_t(1u << l);
            continue;
        }

        // Where the ray starts: off the hit face, or as the shadow start says.
        const Ints start = lanesAt<Ints>(h.start, k);
        const Ints offNormal = start == int32_t(detail::SurfaceShader::ShadowStart::OffNormal);
        const Ints pastFirst = start == int32_t(detail::SurfaceShader::ShadowStart::PastFirstVoxel);
        Floats origin[3], dir[3], offN[3], toN[3];
        for (int a = 0; a < 3; ++a) {
            origin[a] = p[a] + face[a] * 1e-3f;
            offN[a] = p[a] + n[a] * detail::kShadowBiasVoxels;
            origin[a] = offNormal ? offN[a] : origin[a];
            toN[a] = splat(axisOf(L.position, a)) - offN[a];
        }
        const Floats distN = sqrtLanes((toN[0] * toN[0] + toN[1] * toN[1]) + toN[2] * toN[2]);
        Ints now = offNormal & ~(distN > 0.0f); // lit without a ray
        for (int a = 0; a < 3; ++a) dir[a] = offNormal ? toN[a] / distN : toLight[a];
        const Floats dist = offNormal ? distN : distance;
        Floats tmax = dist;
        if (fp.lightClearance) {
            // LightClearanceView::shadowRayEnd() from the hit point (or the start off the normal).
            Floats q[3];
            for (int a = 0; a < 3; ++a) q[a] = offNormal ? origin[a] : p[a];
            const Floats clear = clearanceLanes(fp.lightClearance[l], q, lit & ~now);
            const Floats end = (dist - clear) + (0.01f + 1e-5f * dist);
            tmax = clear > 0.0f ? (end < dist ? end : dist) : dist;
            now |= ~(tmax > 0.0f);
        }
        now |= pastFirst & ~(tmax > detail::kShadowBiasVoxels);
        for (int a = 0; a < 3; ++a) origin[a] = pastFirst ? origin[a] + dir[a] * detail::kShadowBiasVoxels : origin[a];
        tmax = pastFirst ? tmax - detail::kShadowBiasVoxels : tmax;

        // The walk's box: a ray that misses it meets nothing.
        Ints walks = lit & ~now;
        unsigned walking = 0;
        LaneBoxEntry e;
        if (laneBits(walks) && !active.empty()) {
            e = enterBoxLanes(origin, dir, splat(0.0f), tmax, active);
            walking = laneBits(walks & ~e.miss);
        }
        const unsigned litBits = laneBits(lit);
        const uint8_t bit = uint8_t(1u << l);
        for (int i = 0; i < count; ++i) {
            if (!((litBits >> i) & 1u)) continue;
            if (!((walking >> i) & 1u)) {
                h.lit[k + i] |= bit;
                continue;
            }
            h.rayed[k + i] |= bit;
            const int j = rays.n++;
            rays.hit[j] = uint16_t(k + i);
            Ray& r = rays.ray[j];
            r.origin = Vec3(origin[0][i], origin[1][i], origin[2][i]);
            r.dir = Vec3(dir[0][i], dir[1][i], dir[2][i]);
            r.tmin = 0.0f;
            r.tmax = tmax[i];
            rays.boxed[j] = e.boxed(i, origin, dir, active);
        }
    }
}

/// The colours and step counts of the round's hits once their shadow rays
/// are answered: the ambient light, then each light in order where it lit
/// the hit (SurfaceShader::colour()).
VDBVOX_PACKET_TARGET inline void writeDeferredHits(const FrameParams& fp, const DeferredHits& h, Vec4* pixels,
                                                   uint32_t* stepImage, uint64_t& sumSteps, uint32_t& maxSteps)
{
    for (int k = 0; k < h.n; ++k) {
        Vec3 light = fp.ambient;
        for (int l = 0; l < fp.lightCount; ++l) {
            const uint8_t bit = uint8_t(1u << l);
            if ((h.lit[k] & bit) || ((h.rayed[k] & bit) && !(h.occluded[k] & bit)))
                light += fp.lights[l].colour * h.weight[l][k];
        }
        const Vec3 albedo(h.albedo[0][k], h.albedo[1][k], h.albedo[2][k]);
        pixels[h.at[k]] = Vec4(albedo * light, 1.0f);
        const uint32_t steps = h.steps[k];
        if (stepImage) stepImage[h.at[k]] = steps;
        sumSteps += steps;
        maxSteps = steps > maxSteps ? steps : maxSteps;
    }
}

/// A round of deferred hits and one light's rays at a time: per thread, on
/// the heap (some 70 KB).
struct DeferredRound {
    DeferredHits hits;
    ShadowRays rays;
};

/// Lights the round's hits (see DeferredHits) and writes them: their points,
/// then per light its shadow rays set up in lanes and walked through `walk`
/// with the primary rays' visitor, then the colours.
template <class View, class Walk>
VDBVOX_PACKET_TARGET void lightDeferredHits(const View& view, const FrameParams& fp, Walk& walk, DeferredRound& round,
                                            Vec4* pixels, uint32_t* stepImage, uint64_t& sumSteps, uint32_t& maxSteps)
{
    using Visitor = typename Walk::VisitorType;
    DeferredHits& h = round.hits;
    ShadowRays& rays = round.rays;
    enterDeferredHits(h);
    for (int l = 0; l < fp.lightCount; ++l) {
        prepareShadowRays(view, fp, l, h, rays);
        if (rays.n == 0) continue;
        int next = 0;
        int job[kLanes] = {};
        NormalCursor cursors[kLanes];
        alignas(Visitor) unsigned char store[kLanes][sizeof(Visitor)];
        Visitor* visitors[kLanes] = {};
        auto ready = [&](int i, BoxedRay& boxed, Visitor*& visitor) {
            if (next == rays.n) return false;
            const int j = next++;
            job[i] = j;
            cursors[i] = NormalCursor();
            visitor = visitors[i] = visitorAt<Visitor>(store[i], rays.ray[j], fp, cursors[i]);
            boxed = rays.boxed[j];
            return true;
        };
        auto ended = [&](int i, uint32_t walkSteps) {
            const Visitor& v = *visitors[i];
            const int hit = rays.hit[job[i]];
            h.steps[hit] += walkSteps + passedBy(v);
            if (v.hit) h.occluded[hit] |= uint8_t(1u << l);
        };
        streamThroughLanes(walk, ready, ended);
    }
    writeDeferredHits(fp, h, pixels, stepImage, sumSteps, maxSteps);
    h.n = 0;
}

/// The first-hit pixels [x0, x1) x [y0, y1) of a tile, through the lanes:
/// per pixel the ray, start and end that shadePixel() would take and the walk
/// in a lane, then its light — kLanes hits at a time by shadeHits() in frames
/// without shadow rays or gradient normals, else in rounds of the tile's hits
/// by lightDeferredHits(), whose shadow rays ask what the scalar shadow ray
/// asks: the same visitor, or FirstHitVisitor where that one is
/// OcclusionVisitor (both stop at the first span).  `tileStart`: the tile's
/// tileMarchStart() where there is no start-depth map.
template <class View, class Visitor>
VDBVOX_PACKET_TARGET VDBVOX_FORCEINLINE void firstHitPackets(const View& view, const FrameParams& fp,
                                                             const StartDepthMap& starts, float tileStart, int x0,
                                                             int y0, int x1, int y1, Vec4* pixels, uint32_t* stepImage,
                                                             NormalCursor& cursor, BrickNormalsView normalBricks,
                                                             uint64_t& sumSteps, uint32_t& maxSteps)
{
    LaneWalk<typename View::BrickGrid, Visitor> walk(view.brickGrid(), view.marchBounds(), view.maxMarchSteps());
    if constexpr (std::is_same_v<Visitor, detail::SurfaceHitVisitor>) {
        walk.normalBricks = normalBricks;
        walk.normals = &fp.normals;
        walk.bands = fp.brickBands;
    }
    const CoordBBox& bounds = view.marchBounds();
    // What each lane works on: its pixel.
    struct Task {
        size_t at = 0;
        uint32_t steps = 0;
        Ray ray;
    };
    Task tasks[kLanes];
    alignas(Visitor) unsigned char visitorStore[kLanes][sizeof(Visitor)];
    Visitor* visitors[kLanes];
    int nextX = x0, nextY = y0; // the tile's next pixel, in row order
    // Takes the next pixel into (px, py); false when the tile has none left.
    auto takePixel = [&](int& px, int& py) {
        if (nextY >= y1) return false;
        px = nextX;
        py = nextY;
        if (++nextX == x1) {
            nextX = x0;
            ++nextY;
        }
        return true;
    };
    // Frames with a start-depth map set their primary rays up in lanes.
    const bool batched = starts.enabled() && fp.skip.enabled();
    PixelRays batch;
    // Where hits wait for their light: kLanes of them without shadow rays or
    // gradient normals, else a round of the tile's.
    PendingHits hits;
    static thread_local std::unique_ptr<DeferredRound> roundStore;
    DeferredRound* round = nullptr;
    if (fp.shadows || fp.gradientNormals) {
        if (!roundStore) roundStore = std::make_unique<DeferredRound>();
        round = roundStore.get();
    }
    bool roundFull = false; // the stream stopped taking pixels to light the round
    auto countSteps = [&](const Task& task) {
        if (stepImage) stepImage[task.at] = task.steps;
        sumSteps += task.steps;
        maxSteps = task.steps > maxSteps ? task.steps : maxSteps;
    };
    auto write = [&](Task& task, const Vec4& colour) {
        pixels[task.at] = colour;
        countSteps(task);
    };
    auto ready = [&](int i, BoxedRay& boxed, Visitor*& visitor) {
        Task& task = tasks[i];
        if (round && round->hits.n >= DeferredHits::kRound) {
            roundFull = true;
            return false;
        }
        while (true) {
            if (batched) {
                if (batch.next == batch.n) {
                    // The tile's next pixels whose blocks some cube covers, kLanes at a time.
                    batch.n = batch.next = 0;
                    for (int px, py; batch.n < kLanes && takePixel(px, py);) {
                        const float start = starts.at(px, py);
                        if (std::isinf(start)) continue; // no cube covers it: it keeps the background
                        batch.x[batch.n] = px;
                        batch.y[batch.n] = py;
                        batch.start[batch.n] = start;
                        batch.clearAfter[batch.n] = starts.farAt(px, py);
                        ++batch.n;
                    }
                    if (batch.n == 0) return false;
                    preparePixelRays(view, fp, batch);
                }
                const int j = batch.next++;
                task.at = size_t(batch.y[j]) * size_t(fp.width) + size_t(batch.x[j]);
                task.steps = batch.steps[j];
                task.ray = batch.ray[j];
                visitor = visitors[i] = visitorAt<Visitor>(visitorStore[i], task.ray, fp, cursor);
                if (batch.walks[j]) {
                    boxed = batch.boxed[j];
                    return true;
                }
                write(task, fp.background);
                continue;
            }
            int px, py;
            if (!takePixel(px, py)) return false;
            task.at = size_t(py) * size_t(fp.width) + size_t(px);
            task.steps = 0;
            const float start = starts.enabled() ? starts.at(px, py) : tileStart;
            if (std::isinf(start)) continue; // no cube's footprint covers it: it keeps the background
            task.ray = detail::primaryRay(view, fp, px, py, start, task.steps);
            const float clearAfter = starts.enabled() ? starts.farAt(px, py) : FLT_MAX;
            if (clearAfter < task.ray.tmax) task.ray.tmax = clearAfter; // shading reads only the start
            visitor = visitors[i] = visitorAt<Visitor>(visitorStore[i], task.ray, fp, cursor);
            if (boxed.clip(task.ray, bounds)) return true;
            write(task, fp.background); // the walk would end before its first step
        }
    };
    auto ended = [&](int i, uint32_t walkSteps) {
        Task& task = tasks[i];
        const Visitor& v = *visitors[i];
        task.steps += walkSteps + passedBy(v);
        if (!v.hit) {
            write(task, fp.background);
            return;
        }
        // The normal SurfaceShader would shade by, where not the entered
        // face's: the stored one (decoded in the lanes), or the gradient.
        bool coded = false, given = false;
        uint16_t code = 0;
        Vec3 normal(0.0f); // read by the lanes, then not selected
        using Start = detail::SurfaceShader::ShadowStart;
        Start start = Start::OffFace;
        if constexpr (std::is_same_v<Visitor, detail::SurfaceHitVisitor>) {
            if (v.hasNormal) {
                coded = true;
                code = uint16_t(v.entry & 0xFFFFu);
                start = uint16_t(v.entry >> 16) != kNoContour ? Start::PastFirstVoxel : Start::OffNormal;
            }
        }
        if (!coded && fp.gradientNormals) {
            int axis = -1;
            detail::voxelEntry(task.ray, v.span.voxel, axis);
            const Vec3 face = detail::cubeFaceNormal(axis, task.ray.dir);
            normal = detail::gradientNormal(view, v.span.voxel, task.ray.dir, face);
            given = true;
            if (normal != face) start = Start::OffNormal;
        }
        const Vec3 albedo(v.span.value.rf(), v.span.value.gf(), v.span.value.bf());
        if (!round) {
            countSteps(task); // now; the colour with the next kLanes hits
            const int k = hits.n++;
            hits.at[k] = task.at;
            hits.ray[k] = task.ray;
            hits.voxel[k] = v.span.voxel;
            hits.albedo[k] = albedo;
            hits.stored[k] = coded;
            hits.code[k] = code;
            if (hits.n == kLanes) shadeHits(fp, hits, pixels);
            return;
        }
        // Lit with the round's other hits, its steps counted then.
        DeferredHits& h = round->hits;
        const int k = h.n++;
        for (int a = 0; a < 3; ++a) {
            h.origin[a][k] = axisOf(task.ray.origin, a);
            h.dir[a][k] = axisOf(task.ray.dir, a);
            h.voxel[a][k] = float(v.span.voxel[a]);
            h.normal[a][k] = axisOf(normal, a);
            h.albedo[a][k] = axisOf(albedo, a);
        }
        h.tmin[k] = task.ray.tmin;
        h.code[k] = code;
        h.given[k] = given ? -1 : 0;
        h.coded[k] = coded ? -1 : 0;
        h.start[k] = int32_t(start);
        h.at[k] = task.at;
        h.steps[k] = task.steps;
        h.lit[k] = h.rayed[k] = h.occluded[k] = 0;
    };
    do {
        roundFull = false;
        streamThroughLanes(walk, ready, ended);
        if (round && round->hits.n) lightDeferredHits(view, fp, walk, *round, pixels, stepImage, sumSteps, maxSteps);
    } while (roundFull);
    if (hits.n) shadeHits(fp, hits, pixels);
}

/// The first spans of rays[0, n) through the view's brick walk, streamed
/// through the lanes as the tile loop streams pixels (walkFirstHits()).
template <class View>
VDBVOX_PACKET_TARGET void firstHitsOfRays(const View& view, const Ray* rays, size_t n, detail::FirstHitVisitor* hits,
                                          uint32_t* steps)
{
    LaneWalk<typename View::BrickGrid, detail::FirstHitVisitor> walk(view.brickGrid(), view.marchBounds(),
                                                                     view.maxMarchSteps());
    size_t next = 0, slot[kLanes] = {};
    // The next ray that meets the active box, for lane i (the others walk no step).
    auto ready = [&](int i, BoxedRay& boxed, detail::FirstHitVisitor*& visitor) {
        while (next < n) {
            const size_t k = next++;
            hits[k] = detail::FirstHitVisitor();
            steps[k] = 0;
            if (boxed.clip(rays[k], view.marchBounds())) {
                slot[i] = k;
                visitor = &hits[k];
                return true;
            }
        }
        return false;
    };
    streamThroughLanes(walk, ready, [&](int i, uint32_t walkSteps) { steps[slot[i]] = walkSteps; });
}

/// The tile's first-hit pixels in packets, with the visitor the frame's
/// shading needs (the stored normals' surface walk, or the plain first hit).
template <class View>
VDBVOX_PACKET_TARGET void firstHitTile(const View& view, const FrameParams& fp, const StartDepthMap& starts,
                                       float tileStart, int x0, int y0, int x1, int y1, Vec4* pixels,
                                       uint32_t* stepImage, NormalCursor& cursor, BrickNormalsView normalBricks,
                                       uint64_t& sumSteps, uint32_t& maxSteps)
{
    if (fp.normals.enabled())
        firstHitPackets<View, detail::SurfaceHitVisitor>(view, fp, starts, tileStart, x0, y0, x1, y1, pixels, stepImage,
                                                         cursor, normalBricks, sumSteps, maxSteps);
    else
        firstHitPackets<View, detail::FirstHitVisitor>(view, fp, starts, tileStart, x0, y0, x1, y1, pixels, stepImage,
                                                       cursor, BrickNormalsView(), sumSteps, maxSteps);
}

} // namespace vdbvox::packet::VDBVOX_PACKET_ISA
