// morton.h — 3D Morton (Z-order) keys: 21 bits per axis interleaved into 63.
//
// Runs on: host and device.  Bit 3b is x's bit b, 3b+1 is y's, 3b+2 is z's, so
// at octree level L the child index (key >> 3(L-1)) & 7 is x | y<<1 | z<<2:
// Morton order at every level is the octree's breadth-first order.
#pragma once

#include "vdbvox/base/platform.h"

#include <cstdint>

namespace vdbvox {

constexpr int kMortonBitsPerAxis = 21;

VDBVOX_HOSTDEV inline uint64_t mortonSpread(uint32_t v)
{
    uint64_t x = v & 0x1fffffu;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

VDBVOX_HOSTDEV inline uint32_t mortonCompact(uint64_t x)
{
    x &= 0x1249249249249249ull;
    x = (x ^ (x >> 2)) & 0x10c30c30c30c30c3ull;
    x = (x ^ (x >> 4)) & 0x100f00f00f00f00full;
    x = (x ^ (x >> 8)) & 0x1f0000ff0000ffull;
    x = (x ^ (x >> 16)) & 0x1f00000000ffffull;
    x = (x ^ (x >> 32)) & 0x1fffffull;
    return uint32_t(x);
}

/// Key of non-negative coordinates below 2^21.
VDBVOX_HOSTDEV inline uint64_t mortonEncode(uint32_t x, uint32_t y, uint32_t z)
{
    return mortonSpread(x) | (mortonSpread(y) << 1) | (mortonSpread(z) << 2);
}

VDBVOX_HOSTDEV inline void mortonDecode(uint64_t key, uint32_t& x, uint32_t& y, uint32_t& z)
{
    x = mortonCompact(key);
    y = mortonCompact(key >> 1);
    z = mortonCompact(key >> 2);
}

} // namespace vdbvox
