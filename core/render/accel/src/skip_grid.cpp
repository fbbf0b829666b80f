// render/accel/skip_grid.cpp — laying out, marking and distance-transforming
// the empty-space skip grid (host).
#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/base/error.h"

#include <algorithm>

namespace vdbvox {

void chebyshevDistanceTransform(std::vector<uint8_t>& grid, const int32_t dims[3])
{
    const int32_t nx = dims[0], ny = dims[1], nz = dims[2];
    VDBVOX_CHECK(int64_t(nx) * ny * nz == int64_t(grid.size()), "skip grid of ", grid.size(), " cubes is not ", nx, "x",
                 ny, "x", nz);
    for (uint8_t& g : grid) g = g ? 0 : 255;
    auto rowAt = [&](int32_t y, int32_t z) -> uint8_t* {
        if (y < 0 || y >= ny || z < 0 || z >= nz) return nullptr;
        return grid.data() + (int64_t(z) * ny + y) * nx;
    };
    std::vector<uint8_t> above(size_t(nx) + 2, 255);
    std::vector<uint8_t> near(size_t(nx), 255);
    // One raster pass: `dir` +1 forward (the 13 neighbours already visited lie
    // in the previous slice, the previous row, or just before in the row), -1
    // backward.  Per row, the four earlier rows are folded into one (minimum,
    // then a 3-wide minimum along x: the loops vectorise), then the row's own
    // predecessor is applied in one sequential sweep.
    auto pass = [&](int dir) {
        const int32_t z0 = dir > 0 ? 0 : nz - 1, y0 = dir > 0 ? 0 : ny - 1;
        for (int32_t z = z0; z >= 0 && z < nz; z += dir)
            for (int32_t y = y0; y >= 0 && y < ny; y += dir) {
                uint8_t* row = rowAt(y, z);
                const uint8_t* before[4] = {rowAt(y - dir, z - dir), rowAt(y, z - dir), rowAt(y + dir, z - dir),
                                            rowAt(y - dir, z)};
                // above[x + 1]: min over the earlier rows at x; 255 at both ends.
                std::fill(above.begin(), above.end(), uint8_t(255));
                for (const uint8_t* b : before)
                    if (b)
                        for (int32_t x = 0; x < nx; ++x) above[size_t(x) + 1] = std::min(above[size_t(x) + 1], b[x]);
                for (int32_t x = 0; x < nx; ++x) {
                    const uint8_t m = std::min(std::min(above[size_t(x)], above[size_t(x) + 1]), above[size_t(x) + 2]);
                    near[size_t(x)] = m == 255 ? m : uint8_t(m + 1);
                }
                for (int32_t x = 0; x < nx; ++x) row[x] = std::min(row[x], near[size_t(x)]);
                if (dir > 0) {
                    for (int32_t x = 1; x < nx; ++x)
                        if (row[x - 1] < 255) row[x] = std::min(row[x], uint8_t(row[x - 1] + 1));
                } else {
                    for (int32_t x = nx - 2; x >= 0; --x)
                        if (row[x + 1] < 255) row[x] = std::min(row[x], uint8_t(row[x + 1] + 1));
                }
            }
    };
    pass(+1);
    pass(-1);
}

SkipGrid SkipGrid::fromOccupancy(const int32_t origin[3], const int32_t dims[3], int log2Cell,
                                 std::vector<uint8_t> occupancy, bool distances)
{
    VDBVOX_CHECK(log2Cell >= 0 && log2Cell <= 20, "skip grid cube of 2^", log2Cell, " voxels is out of range");
    SkipGrid g;
    for (int a = 0; a < 3; ++a) {
        VDBVOX_CHECK(dims[a] > 0, "skip grid dimensions must be positive");
        g.mLayout.origin[a] = origin[a];
        g.mLayout.dims[a] = dims[a];
    }
    g.mLayout.log2Cell = log2Cell;
    if (distances) {
        chebyshevDistanceTransform(occupancy, dims);
    } else {
        for (uint8_t& c : occupancy) c = c ? 0 : 1;
    }
    g.mDistance = std::move(occupancy);
    return g;
}

SkipGridView SkipGrid::view() const
{
    SkipGridView v;
    if (mDistance.empty()) return v;
    v.distance = mDistance.data();
    for (int a = 0; a < 3; ++a) {
        v.origin[a] = mLayout.origin[a];
        v.dims[a] = mLayout.dims[a];
    }
    v.log2Cell = mLayout.log2Cell;
    return v;
}

SkipGrid SkipGrid::build(const CoordBBox& bounds, const int32_t cellOrigin[3], int log2Cell, bool distances,
                         const MarkOccupied& markOccupied)
{
    if (bounds.empty()) return SkipGrid();
    // Cubes align to the view's cell grid; one empty cube of margin on each
    // side holds the points where rays enter.  Arithmetic shifts: floor
    // division, for negative coordinates too.
    CubeGridLayout layout;
    layout.log2Cell = log2Cell > 0 ? log2Cell : 3;
    auto place = [&]() {
        int64_t cells = 1;
        for (int a = 0; a < 3; ++a) {
            const int64_t g = cellOrigin[a];
            const int32_t first = int32_t((int64_t(bounds.min[a]) - g) >> layout.log2Cell) - 1;
            const int32_t last = int32_t((int64_t(bounds.max[a]) - g) >> layout.log2Cell) + 1;
            layout.origin[a] = int32_t(g + int64_t(first) * (int64_t(1) << layout.log2Cell)); // first may be -1
            layout.dims[a] = last - first + 1;
            cells *= layout.dims[a];
        }
        return cells;
    };
    while (place() > kMaxCells && log2Cell <= 0) ++layout.log2Cell;
    std::vector<uint8_t> occupancy(size_t(layout.cubeCount()), 0);
    markOccupied(layout, occupancy);
    return fromOccupancy(layout.origin, layout.dims, layout.log2Cell, std::move(occupancy), distances);
}

} // namespace vdbvox
