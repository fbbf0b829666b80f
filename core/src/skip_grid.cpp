// skip_grid.cpp — building the empty-space skip grid of a view (host).
#include "vdbvox/skip_grid.h"
#include "vdbvox/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <type_traits>

namespace vdbvox {

namespace {

int32_t floorShift(int64_t v, int log2)
{
    return int32_t(v >> log2);
} // arithmetic: floor division

/// Marks each cube that may hold a voxel, asking the view's own walker for
/// the cell at the cube's corner: a cell at least a cube wide answers for the
/// whole cube (and, when wider, for the next cubes along x too); a finer one
/// means the cube has structure inside and may hold something.  Cubes align to
/// the walker's grid, so a cell never straddles two cubes.
template <class Walker, class MakeWalker>
void markOccupied(const CoordBBox& bounds, const int32_t origin[3], const int32_t dims[3], int log2Cell,
                  std::vector<uint8_t>& occupancy, MakeWalker makeWalker)
{
    const int32_t cube = int32_t(1) << log2Cell;
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, dims[2]), [&](const tbb::blocked_range<int32_t>& r) {
        Walker walker = makeWalker();
        for (int32_t cz = r.begin(); cz != r.end(); ++cz)
            for (int32_t cy = 0; cy < dims[1]; ++cy) {
                uint8_t* row = occupancy.data() + (int64_t(cz) * dims[1] + cy) * dims[0];
                int32_t corner[3] = {0, origin[1] + cy * cube, origin[2] + cz * cube};
                const bool rowMeetsBounds = corner[1] <= bounds.max.y && corner[1] + cube - 1 >= bounds.min.y &&
                                            corner[2] <= bounds.max.z && corner[2] + cube - 1 >= bounds.min.z;
                int32_t cx = 0;
                while (cx < dims[0]) {
                    corner[0] = origin[0] + cx * cube;
                    // Cubes outside the active bounds hold nothing (and may lie
                    // outside the structure, where walkers do not look).
                    if (!rowMeetsBounds || corner[0] > bounds.max.x || corner[0] + cube - 1 < bounds.min.x) {
                        row[cx++] = 0;
                        continue;
                    }
                    int log2Size = 0;
                    const uint32_t colour = walker.cellAt(corner, log2Size);
                    if (log2Size < log2Cell) {
                        row[cx++] = 1;
                        continue;
                    }
                    // Non-empty exactly as marchCells() decides it.
                    const uint8_t occupied = (colour & 0xffu) != 0u ? 1 : 0;
                    const int32_t size = int32_t(1) << log2Size;
                    const int32_t cellStart = ((corner[0] - walker.gridOrigin[0]) & ~(size - 1)) + walker.gridOrigin[0];
                    const int32_t covered = std::max<int32_t>(1, (cellStart + size - corner[0]) >> log2Cell);
                    const int32_t end = std::min(dims[0], cx + covered);
                    std::fill(row + cx, row + end, occupied);
                    cx = end;
                }
            }
    });
}

/// The same marks for an octree, read from its nodes instead of asked cube by
/// cube: one visit per node at or above the cube level.  A node at the cube
/// level holds something; a uniform cell or (at a coarse level of detail) a
/// node rendered as one cell marks every cube it covers.
struct OctreeMarker {
    const OctreeView& tree;
    const int32_t* origin;
    const int32_t* dims;
    int log2Cell;
    std::vector<uint8_t>& occupancy;

    void markBlock(const int32_t corner[3], int log2Size)
    {
        int32_t lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::max<int32_t>(0, (corner[a] - origin[a]) >> log2Cell);
            hi[a] = std::min<int32_t>(
                dims[a] - 1, int32_t((int64_t(corner[a]) + (int64_t(1) << log2Size) - 1 - origin[a]) >> log2Cell));
        }
        for (int32_t z = lo[2]; z <= hi[2]; ++z)
            for (int32_t y = lo[1]; y <= hi[1]; ++y)
                std::fill_n(occupancy.begin() + ((int64_t(z) * dims[1] + y) * dims[0] + lo[0]),
                            std::max(0, hi[0] - lo[0] + 1), uint8_t(1));
    }
};

} // namespace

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
        g.mOrigin[a] = origin[a];
        g.mDims[a] = dims[a];
    }
    g.mLog2Cell = log2Cell;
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
        v.origin[a] = mOrigin[a];
        v.dims[a] = mDims[a];
    }
    v.log2Cell = mLog2Cell;
    return v;
}

SkipGrid SkipGrid::build(const VolumeView& view, int log2Cell, bool distances)
{
    return std::visit(
        [&](const auto& v) -> SkipGrid {
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, DenseView>) {
                return SkipGrid(); // the baseline keeps only its bounds clip
            } else {
                const CoordBBox bounds = v.bounds();
                if (bounds.empty()) return SkipGrid();
                if constexpr (std::is_same_v<V, NanoVdbView>) {
                    if (!v.grid) return SkipGrid();
                }
                auto makeWalker = [&v]() {
                    if constexpr (std::is_same_v<V, OctreeView>) return OctreeView::Walker(v);
                    else return NanoVdbView::Walker(*v.grid);
                };
                using Walker = decltype(makeWalker());
                const Walker probe = makeWalker();
                // Cubes align to the walker's cell grid; one empty cube of
                // margin on each side holds the points where rays enter.
                int cell = log2Cell > 0 ? log2Cell : 3;
                int32_t origin[3], dims[3];
                auto place = [&]() {
                    int64_t cells = 1;
                    for (int a = 0; a < 3; ++a) {
                        const int64_t g = probe.gridOrigin[a];
                        const int32_t first = floorShift(int64_t(bounds.min[a]) - g, cell) - 1;
                        const int32_t last = floorShift(int64_t(bounds.max[a]) - g, cell) + 1;
                        origin[a] = int32_t(g + int64_t(first) * (int64_t(1) << cell)); // first may be -1
                        dims[a] = last - first + 1;
                        cells *= dims[a];
                    }
                    return cells;
                };
                while (place() > kMaxCells && log2Cell <= 0) ++cell;
                const size_t cubes = size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]);
                std::vector<uint8_t> occupancy(cubes, 0);
                if constexpr (std::is_same_v<V, OctreeView>) {
                    const OctreeHeader& h = v.header;
                    OctreeMarker marker{v, origin, dims, cell, occupancy};
                    if (h.flags & kOctreeRootIsLeaf) {
                        if ((h.rootColour & 0xffu) != 0u) marker.markBlock(h.origin, int(h.depth));
                    } else {
                        // Stop at the cube level, or at the level of detail
                        // when that is coarser (its nodes render as cells).
                        walkOctreeDownTo(
                            v, std::max(cell, v.lodLevel),
                            [&](int level, uint32_t node, const int32_t corner[3]) {
                                if (level > v.lodLevel || (v.nodeColour(level, node) & 0xffu) != 0u)
                                    marker.markBlock(corner, level);
                            },
                            [&](int log2Size, const int32_t corner[3], uint32_t colour, bool) {
                                if ((colour & 0xffu) != 0u) marker.markBlock(corner, log2Size);
                            });
                    }
                } else {
                    markOccupied<Walker>(bounds, origin, dims, cell, occupancy, makeWalker);
                }
                return fromOccupancy(origin, dims, cell, std::move(occupancy), distances);
            }
        },
        view);
}

} // namespace vdbvox
