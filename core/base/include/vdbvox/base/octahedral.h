// octahedral.h — unit vectors in 16 bits: the octahedral map (Meyer et al.
// 2010; compared in Cigolle et al. 2014, "A Survey of Efficient
// Representations for Independent Unit Vectors").
//
// Runs on: host and device.  The sphere is projected onto the octahedron
// |x|+|y|+|z| = 1, whose lower half is folded over the upper one, giving a
// square [-1,1]^2; each coordinate is stored as an 8-bit signed-normalised
// integer.  Encoding picks, of the four grid points around the exact
// projection, the one whose decoded vector lies closest to the input (the
// survey's "precise" variant): the largest angular error measured is 0.64°
// (tests/unit/base/test_octahedral.cpp measures it and states the bound),
// against about 0.9° for plain rounding.  Decoding is exact in float for the
// given code, so every renderer, CPU and CUDA, shades the same normal.
//
// Layout of the 16-bit code: bits 15..8 the u byte, 7..0 the v byte, each
// the two's-complement value round(127 * coordinate) in -127..127.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/platform.h"

#include <cmath>
#include <cstdint>

namespace vdbvox {

/// The largest angle between a unit vector and the decoding of its code, in
/// degrees: 0.64° measured over 2M random directions, with a margin (the test checks it).
constexpr double kOctahedralMaxErrorDegrees = 0.7;

namespace detail {

VDBVOX_HOSTDEV inline float signNotZero(float v)
{
    return v >= 0.0f ? 1.0f : -1.0f;
}

VDBVOX_HOSTDEV inline Vec3 decodeOctahedralPoint(float u, float v)
{
    Vec3 n(u, v, 1.0f - fabsf(u) - fabsf(v));
    if (n.z < 0.0f) { // the folded lower half
        const float x = n.x;
        n.x = (1.0f - fabsf(n.y)) * signNotZero(x);
        n.y = (1.0f - fabsf(x)) * signNotZero(n.y);
    }
    const float len = sqrtf(n.x * n.x + n.y * n.y + n.z * n.z);
    return n / len;
}

VDBVOX_HOSTDEV inline uint16_t packOctahedral(int u, int v)
{
    return uint16_t((uint32_t(uint8_t(int8_t(u))) << 8) | uint32_t(uint8_t(int8_t(v))));
}

} // namespace detail

/// The unit vector a code stands for.
VDBVOX_HOSTDEV inline Vec3 decodeOctahedral(uint16_t code)
{
    // -128 is never written; a file's -128 reads as -127 (inside the square).
    const int iu = int8_t(uint8_t(code >> 8)), iv = int8_t(uint8_t(code & 0xFFu));
    const float u = float(iu < -127 ? -127 : iu) * (1.0f / 127.0f);
    const float v = float(iv < -127 ? -127 : iv) * (1.0f / 127.0f);
    return detail::decodeOctahedralPoint(u, v);
}

/// The point of the octahedron |x|+|y|+|z| = 1 a code stands for: the
/// decoded direction before normalisation (no square root), for tests that
/// only need a plane's orientation (contours, views/normal_view.h).
VDBVOX_HOSTDEV inline Vec3 octahedronPoint(uint16_t code)
{
    const int iu = int8_t(uint8_t(code >> 8)), iv = int8_t(uint8_t(code & 0xFFu));
    const float u = float(iu < -127 ? -127 : iu) * (1.0f / 127.0f);
    const float v = float(iv < -127 ? -127 : iv) * (1.0f / 127.0f);
    Vec3 n(u, v, 1.0f - fabsf(u) - fabsf(v));
    if (n.z < 0.0f) {
        const float x = n.x;
        n.x = (1.0f - fabsf(n.y)) * detail::signNotZero(x);
        n.y = (1.0f - fabsf(x)) * detail::signNotZero(n.y);
    }
    return n;
}

/// The code of the direction `n` (any length > 0; a zero or non-finite
/// vector encodes +z).  Of the four codes around the exact projection, the
/// one that decodes closest to `n`.
VDBVOX_HOSTDEV inline uint16_t encodeOctahedral(Vec3 n)
{
    const float l1 = fabsf(n.x) + fabsf(n.y) + fabsf(n.z);
    if (!(l1 > 0.0f) || !(l1 < INFINITY)) return detail::packOctahedral(0, 0);
    n /= l1;
    float u = n.x, v = n.y;
    if (n.z < 0.0f) { // fold the lower half over the upper one
        u = (1.0f - fabsf(n.y)) * detail::signNotZero(n.x);
        v = (1.0f - fabsf(n.x)) * detail::signNotZero(n.y);
    }
    const float su = u * 127.0f, sv = v * 127.0f;
    const int u0 = int(floorf(su)), v0 = int(floorf(sv));
    // Distances in double: near the folded pole, candidates a float step
    // apart differ by less than float resolution (the round-trip test).
    const double nl = sqrt(double(n.x) * n.x + double(n.y) * n.y + double(n.z) * n.z);
    const double ux = n.x / nl, uy = n.y / nl, uz = n.z / nl;
    int bestU = 0, bestV = 0;
    double bestDistance = INFINITY; // squared chord: exact where a cosine rounds to 1
    for (int du = 0; du <= 1; ++du)
        for (int dv = 0; dv <= 1; ++dv) {
            const int cu = u0 + du < -127 ? -127 : (u0 + du > 127 ? 127 : u0 + du);
            const int cv = v0 + dv < -127 ? -127 : (v0 + dv > 127 ? 127 : v0 + dv);
            const Vec3 d = detail::decodeOctahedralPoint(float(cu) * (1.0f / 127.0f), float(cv) * (1.0f / 127.0f));
            const double ex = d.x - ux, ey = d.y - uy, ez = d.z - uz;
            const double dist = ex * ex + ey * ey + ez * ez;
            if (dist < bestDistance) {
                bestDistance = dist;
                bestU = cu;
                bestV = cv;
            }
        }
    // Folded corners: with |v| = 1 the sign of u decodes to nothing (and the
    // other way round), so two codes name one vector.  The positive one is
    // the code, so decode-then-encode gives every code back (a .vdb's float
    // normals read back to the bits they were written from).
    const bool folded = (bestU < 0 ? -bestU : bestU) + (bestV < 0 ? -bestV : bestV) > 127;
    if (folded && (bestV == 127 || bestV == -127)) bestU = bestU < 0 ? -bestU : bestU;
    if (folded && (bestU == 127 || bestU == -127)) bestV = bestV < 0 ? -bestV : bestV;
    return detail::packOctahedral(bestU, bestV);
}

} // namespace vdbvox
