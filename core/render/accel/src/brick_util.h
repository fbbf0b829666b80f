// render/accel/src/brick_util.h — what the views with occupancy bricks and a
// cube table (the octree's and the DAG's) share: setting a brick's bits,
// the table cubes a cell covers, and whether a table lies on the skip
// grid's cubes (the start-depth refinements' precondition).  Runs on: host.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/views/skip_grid.h"

#include <algorithm>
#include <cstdint>

namespace vdbvox {

/// Sets the bits of the cube [x0, x0 + n)^3 of a brick (8 words, word z
/// holding bit x + 8y).
inline void fillBrickBits(uint64_t* words, int x0, int y0, int z0, int n)
{
    const uint64_t row = ((uint64_t(1) << n) - 1) << x0;
    uint64_t slice = 0;
    for (int y = y0; y < y0 + n; ++y) slice |= row << (8 * y);
    for (int z = z0; z < z0 + n; ++z) words[z] |= slice;
}

/// The 8x8 bit matrix `m` (bit c of byte r: row r, column c) transposed:
/// bit r of byte c.  Three rounds that swap ever larger off-diagonal blocks
/// (1x1 bits, 2x2, 4x4) in place, as the classic recursive bit transpose.
inline uint64_t transposeBits8x8(uint64_t m)
{
    uint64_t t = (m ^ (m >> 7)) & 0x00AA00AA00AA00AAull;
    m ^= t ^ (t << 7);
    t = (m ^ (m >> 14)) & 0x0000CCCC0000CCCCull;
    m ^= t ^ (t << 14);
    t = (m ^ (m >> 28)) & 0x00000000F0F0F0F0ull;
    m ^= t ^ (t << 28);
    return m;
}

/// The cubes [lo, hi] (inclusive, per axis) of a grid of 2^log2Cube cubes
/// at `origin`, `dims` per axis, that the cell [corner, corner +
/// 2^log2Size)^3 covers, clipped to the grid (empty when lo > hi).
inline void cubesCovering(const int32_t corner[3], int log2Size, const int32_t origin[3], const int32_t dims[3],
                          int log2Cube, int32_t lo[3], int32_t hi[3])
{
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max<int32_t>(0, (corner[a] - origin[a]) >> log2Cube);
        hi[a] = std::min<int32_t>(dims[a] - 1,
                                  int32_t((int64_t(corner[a]) + (int64_t(1) << log2Size) - 1 - origin[a]) >> log2Cube));
    }
}

/// Whether a view's table of 8^3 cubes at `origin`, `dims` per axis lies
/// exactly on the skip grid's cubes, so the start-depth map may ask it about
/// the grid's own cube indices (the refinements' precondition).
inline bool cubeTableOnSkipGrid(const SkipGridView& grid, const int32_t origin[3], const int32_t dims[3])
{
    if (!grid.enabled() || grid.log2Cell != 3) return false;
    for (int a = 0; a < 3; ++a)
        if (origin[a] != grid.origin[a] || dims[a] != grid.dims[a]) return false;
    return true;
}

} // namespace vdbvox
