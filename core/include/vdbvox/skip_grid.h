// skip_grid.h — builds and owns the empty-space skip grid of a render view.
//
// Runs on: host.  The grid itself, and how a ray uses it, is
// views/skip_grid.h (host and device).  The CPU renderer builds one per frame
// from a hierarchical view: for the octree one visit per node down to the
// cube level (walkOctreeDownTo), for NanoVDB one cellAt() per coarse cube with
// whole empty nodes marked in one go; then a Chebyshev distance transform.  The dense view gets none: it is the baseline whose only
// empty-space skipping is the clip to the active bounds.
#pragma once

#include "vdbvox/views/skip_grid.h"
#include "vdbvox/views/volume_view.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vdbvox {

class SkipGrid {
public:
    SkipGrid() = default;

    /// The grid of a view's cubes of 2^log2Cell voxels (0: chosen from the
    /// bounds, 8 voxels unless that makes more than kMaxCells cubes).  Empty
    /// (disabled) for dense views and empty volumes.
    /// `distances` false: occupancy only (0 for a cube that may hold a voxel,
    /// 1 for any other), which spares the serial distance transform (~3 ms at
    /// 512^3) when only occupancy is used — the start-depth map of a
    /// perspective frame; rays then make no jumps of their own.
    static SkipGrid build(const VolumeView& view, int log2Cell = 0, bool distances = true);

    /// The grid of explicit occupancy (1: the cube may hold a voxel), dims[0]
    /// fastest; the grid's cube (0,0,0) starts at voxel `origin`.
    static SkipGrid fromOccupancy(const int32_t origin[3], const int32_t dims[3], int log2Cell,
                                  std::vector<uint8_t> occupancy, bool distances = true);

    bool enabled() const { return !mDistance.empty(); }
    SkipGridView view() const;
    std::size_t bytes() const { return mDistance.size(); }
    int cellSize() const { return 1 << mLog2Cell; }
    const int32_t* dims() const { return mDims; }
    const std::vector<uint8_t>& distances() const { return mDistance; }

    /// Most cubes a grid may have (4 MiB of distances).
    static constexpr int64_t kMaxCells = int64_t(1) << 22;

private:
    std::vector<uint8_t> mDistance;
    int32_t mOrigin[3] = {0, 0, 0};
    int32_t mDims[3] = {0, 0, 0};
    int mLog2Cell = 3;
};

/// Replaces occupancy (1 occupied, 0 empty) with the Chebyshev distance, in
/// cubes, to the nearest occupied cube, capped at 255 (255 also when there is
/// none).  Exact: a forward and a backward raster pass over the 26 neighbours
/// (the chessboard chamfer, Rosenfeld & Pfaltz 1966).
void chebyshevDistanceTransform(std::vector<uint8_t>& grid, const int32_t dims[3]);

} // namespace vdbvox
