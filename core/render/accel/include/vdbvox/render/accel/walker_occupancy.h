// render/accel/walker_occupancy.h — skip-grid occupancy asked of a view's
// own cell walker, one query per cube.
//
// Runs on: host (TBB).  Serves any view whose march is marchCells() with a
// Walker (cellAt(), gridOrigin): the NanoVDB view uses it, and a new view with
// a walker can opt into the skip grid and start-depth map with it alone.
// The octree reads its nodes instead (octree_acceleration.cpp), which is
// cheaper than a query per cube.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/render/accel/skip_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace vdbvox {

/// Marks each cube of `layout` that may hold a voxel, asking a view's own cell
/// walker (the Walker of marchCells(), views/cell_march.h) for
/// the cell at the cube's corner: a cell at least a cube wide answers for the
/// whole cube (and, when wider, for the next cubes along x too); a finer one
/// means the cube has structure inside and may hold something.  Cubes align to
/// the walker's grid, so a cell never straddles two cubes.
/// `makeWalker()` gives a fresh walker per task; `bounds` are the view's active
/// bounds (cubes outside them are left empty).  Parallel over z-slices.
template <class Walker, class MakeWalker>
void markOccupiedByWalker(const CoordBBox& bounds, const CubeGridLayout& layout, std::vector<uint8_t>& occupancy,
                          MakeWalker makeWalker)
{
    const int32_t* origin = layout.origin;
    const int32_t* dims = layout.dims;
    const int log2Cell = layout.log2Cell;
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

} // namespace vdbvox
