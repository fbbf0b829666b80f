// render/accel/skip_grid.h — builds and owns the empty-space skip grid of a frame.
//
// Runs on: host.  The grid itself, and how a ray uses it, is
// views/skip_grid.h (SkipGridView, host and device).  This owner lays the
// grid's cubes over a view's active bounds, aligned to the view's own cell
// grid, lets the view mark the cubes that may hold a voxel (each view that
// offers acceleration does so in its ViewAcceleration specialisation:
// view_acceleration.h), and turns the marks into Chebyshev distances.  It
// knows no view type.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/views/skip_grid.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace vdbvox {

/// Where a grid's cubes lie: cube (0,0,0) starts at voxel `origin`, dims[0]
/// fastest, each cube 2^log2Cell voxels wide.
struct CubeGridLayout {
    int32_t origin[3] = {0, 0, 0};
    int32_t dims[3] = {0, 0, 0};
    int log2Cell = 3;

    int64_t cubeCount() const { return int64_t(dims[0]) * dims[1] * dims[2]; }
    int64_t index(int32_t x, int32_t y, int32_t z) const { return (int64_t(z) * dims[1] + y) * dims[0] + x; }
};

class SkipGrid {
public:
    /// Sets occupancy[i] = 1 for every cube of `layout` that may hold a voxel
    /// (the vector arrives zero-filled, one entry per cube).
    using MarkOccupied = std::function<void(const CubeGridLayout& layout, std::vector<uint8_t>& occupancy)>;

    SkipGrid() = default;

    /// The grid over `bounds` (the active voxels; empty gives a disabled
    /// grid), one empty cube of margin on each side for the points where rays
    /// enter, cubes aligned to `cellOrigin` — the corner of the view's cell
    /// grid, so no cell straddles two cubes.  `log2Cell` 0 chooses 8 voxels,
    /// or larger cubes where that would make more than kMaxCells of them.
    /// `distances` false: occupancy only (0 for a cube that may hold a voxel,
    /// 1 for any other), which spares the serial distance transform when only
    /// occupancy is used — the start-depth map of a perspective frame; rays
    /// then make no jumps of their own.
    static SkipGrid build(const CoordBBox& bounds, const int32_t cellOrigin[3], int log2Cell, bool distances,
                          const MarkOccupied& markOccupied);

    /// The grid of explicit occupancy (1: the cube may hold a voxel), dims[0]
    /// fastest; the grid's cube (0,0,0) starts at voxel `origin`.
    static SkipGrid fromOccupancy(const int32_t origin[3], const int32_t dims[3], int log2Cell,
                                  std::vector<uint8_t> occupancy, bool distances = true);

    bool enabled() const { return !mDistance.empty(); }
    /// The device view; valid while this object lives and is not moved.
    SkipGridView view() const;
    std::size_t bytes() const { return mDistance.size(); }
    int cellSize() const { return 1 << mLayout.log2Cell; }
    const int32_t* dims() const { return mLayout.dims; }
    const std::vector<uint8_t>& distances() const { return mDistance; }

    /// Most cubes a grid may have (4 MiB of distances).
    static constexpr int64_t kMaxCells = int64_t(1) << 22;

private:
    std::vector<uint8_t> mDistance;
    CubeGridLayout mLayout;
};

/// Replaces occupancy (1 occupied, 0 empty) with the Chebyshev distance, in
/// cubes, to the nearest occupied cube, capped at 255 (255 also when there is
/// none).  Exact: a forward and a backward raster pass over the 26 neighbours
/// (the chessboard chamfer, Rosenfeld & Pfaltz 1966).
void chebyshevDistanceTransform(std::vector<uint8_t>& grid, const int32_t dims[3]);

} // namespace vdbvox
