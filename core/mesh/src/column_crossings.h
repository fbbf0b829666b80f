// column_crossings.h — private to the mesh concern: where the vertical line
// through each column of voxel centres crosses a mesh, and the winding
// path's entry point.  Runs on: host.
//
// Both solid paths start from the crossings: the exact path pairs them by
// parity; the winding path uses them only as the places where the inside can
// change, so it evaluates the winding number once or a few times between two
// crossings instead of at every voxel.
#pragma once

#include "vdbvox/mesh/solid_voxelizer.h"

#include <tbb/task_arena.h>

#include <cstdint>
#include <vector>

namespace vdbvox {

struct ColumnCrossing {
    uint64_t column; ///< x * ny + y in the placement's extent
    double z;        ///< index-space height of the crossing
    uint32_t colour; ///< packed Rgba8 of the crossed triangle's material
    /// How the winding number changes going up through it: +1 where the
    /// triangle faces down (the column enters), -1 where it faces up.
    int8_t jump;
};

/// Every crossing of the column lines (x + 0.5, y + 0.5) by a triangle, each
/// counted once by the top-left rule (CGAL's exact orientation predicate),
/// sorted by column, then height.  Defined in solid_voxelizer.cpp (the CGAL unit).
std::vector<ColumnCrossing> columnCrossings(const Mesh& mesh, const GridPlacement& placement, tbb::task_arena& arena);

/// The winding path (winding_solid.cpp): orientation repair, the hierarchy,
/// and the inside decided per stretch between crossings.
SolidRuns voxelizeSolidByWinding(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats, int threads,
                                 SolidReport& report);

} // namespace vdbvox
