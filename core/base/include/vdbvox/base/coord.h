// coord.h — integer voxel coordinates and inclusive index-space boxes.
//
// Runs on: host and device.  Plain values, trivially copyable.
// Index space: voxel (i,j,k) covers the unit cube [i,i+1) x [j,j+1) x [k,k+1).
// Boxes are inclusive on both ends (as in OpenVDB's CoordBBox).
#pragma once

#include "vdbvox/base/platform.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct Coord {
    int32_t x = 0, y = 0, z = 0;

    VDBVOX_HOSTDEV constexpr Coord() = default;
    VDBVOX_HOSTDEV constexpr Coord(int32_t xx, int32_t yy, int32_t zz) : x(xx), y(yy), z(zz) {}

    VDBVOX_HOSTDEV constexpr int32_t operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
    VDBVOX_HOSTDEV constexpr bool operator==(const Coord& o) const { return x == o.x && y == o.y && z == o.z; }
    VDBVOX_HOSTDEV constexpr bool operator!=(const Coord& o) const { return !(*this == o); }
    /// Lexicographic (x, then y, then z): the order of sorted voxel batches.
    VDBVOX_HOSTDEV constexpr bool operator<(const Coord& o) const
    {
        return x != o.x ? x < o.x : (y != o.y ? y < o.y : z < o.z);
    }
    VDBVOX_HOSTDEV constexpr Coord operator+(const Coord& o) const { return {x + o.x, y + o.y, z + o.z}; }
    VDBVOX_HOSTDEV constexpr Coord operator-(const Coord& o) const { return {x - o.x, y - o.y, z - o.z}; }
};

struct CoordBBox {
    Coord min{0, 0, 0};
    Coord max{-1, -1, -1}; ///< inclusive; min > max on any axis means empty

    VDBVOX_HOSTDEV constexpr CoordBBox() = default;
    VDBVOX_HOSTDEV constexpr CoordBBox(const Coord& lo, const Coord& hi) : min(lo), max(hi) {}

    /// The box [0, dim-1] on every axis.
    VDBVOX_HOSTDEV static constexpr CoordBBox fromDim(int32_t nx, int32_t ny, int32_t nz)
    {
        return CoordBBox(Coord(0, 0, 0), Coord(nx - 1, ny - 1, nz - 1));
    }

    VDBVOX_HOSTDEV constexpr bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
    VDBVOX_HOSTDEV constexpr int64_t dim(int axis) const
    {
        return empty() ? 0 : int64_t(max[axis]) - int64_t(min[axis]) + 1;
    }
    VDBVOX_HOSTDEV constexpr int64_t volume() const { return dim(0) * dim(1) * dim(2); }
    VDBVOX_HOSTDEV constexpr bool contains(const Coord& c) const
    {
        return c.x >= min.x && c.x <= max.x && c.y >= min.y && c.y <= max.y && c.z >= min.z && c.z <= max.z;
    }
    /// Grows the box to include c.
    VDBVOX_HOSTDEV void expand(const Coord& c)
    {
        if (empty()) {
            min = max = c;
            return;
        }
        min = Coord(c.x < min.x ? c.x : min.x, c.y < min.y ? c.y : min.y, c.z < min.z ? c.z : min.z);
        max = Coord(c.x > max.x ? c.x : max.x, c.y > max.y ? c.y : max.y, c.z > max.z ? c.z : max.z);
    }
    VDBVOX_HOSTDEV void expand(const CoordBBox& b)
    {
        if (b.empty()) return;
        expand(b.min);
        expand(b.max);
    }
    VDBVOX_HOSTDEV constexpr bool operator==(const CoordBBox& o) const
    {
        return (empty() && o.empty()) || (min == o.min && max == o.max);
    }
};

static_assert(std::is_trivially_copyable_v<Coord>);
static_assert(std::is_trivially_copyable_v<CoordBBox>);

} // namespace vdbvox
