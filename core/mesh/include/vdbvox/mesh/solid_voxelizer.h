// mesh/solid_voxelizer.h — the interior of a mesh as voxels: exact parity
// for closed meshes, the generalized winding number for every other.
//
// Runs on: host.  voxelizeSolid() is thread-safe (it only reads the mesh).
// Its one source file is the only code of the mesh concern that uses CGAL
// (compiled as its own object library: CGAL's -frounding-math stays out of
// the rest).
#pragma once

#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/orientation.h"
#include "vdbvox/mesh/voxelizer.h"

#include <string>
#include <vector>

namespace vdbvox {

/// How the inside is decided (--solid, --solid=exact, --solid=winding).
enum class SolidMethod {
    Auto,    ///< exact on closed, consistently oriented meshes, else winding
    Exact,   ///< exact parity; meshes that do not bound a volume are refused
    Winding, ///< the generalized winding number on any mesh
};

/// What decided the inside, and what it cost.
struct SolidReport {
    SolidMethod method = SolidMethod::Exact; ///< the one used (never Auto)
    /// Why, for the user: "closed and consistently oriented: inside by exact
    /// parity" or "6 boundary edges: inside by winding number".
    std::string reason;
    OrientationRepair repair;           ///< the winding path's repair of the soup
    uint64_t evaluations = 0;           ///< winding-number queries, all tiers
    uint64_t closeEvaluations = 0;      ///< queries looked at again, closer (|w - 0.5| < kWindingCloseBand)
    uint64_t undecidedEvaluations = 0;  ///< queries still within 0.01 of 0.5 after the closer look
    uint64_t stretches = 0;             ///< column stretches between crossings
    uint64_t stretchesVoxelByVoxel = 0; ///< stretches whose samples disagreed, evaluated at every voxel
    uint64_t featureEdges = 0;          ///< boundary, non-manifold and unreconciled edges after the repair
    uint64_t predictedColumns = 0;      ///< columns decided by the crossings' jumps (two or three queries)
    uint64_t mispredictedColumns = 0;   ///< columns whose checks failed (next to a hole's film)
};

/// Inside voxels [z0, z1] of column (x, y), one colour.
struct SolidRun {
    int32_t y, z0, z1;
    uint32_t colour; ///< packed Rgba8
};

/// A solid as runs along z, row by row of x: what both fills produce.  A
/// solid's voxels grow with its volume, its runs with its surface (a 1024^3
/// bunny: 213 M voxels, ~2 M runs), so a big solid is kept as runs and
/// handed to a backend a box at a time (OctreeVolume::buildByChunks, or
/// slabs for the others) instead of as one list of voxels.
class SolidRuns {
public:
    SolidRuns() = default;
    /// rows[i]: the runs of row x = firstX + i, ascending (y, z0), disjoint.
    SolidRuns(int32_t firstX, std::vector<std::vector<SolidRun>> rows);
    uint64_t voxelCount() const { return mVoxels; }
    uint64_t runCount() const { return mRuns; }
    /// Appends the voxels inside `box`, sorted by Coord (x, y, z).
    /// Thread-safe (reads only).
    void voxelsIn(const CoordBBox& box, VoxelRecords& out) const;
    /// True, with the colour, when one run of one colour covers every
    /// column of `box` through its whole height (a box inside the solid).
    bool uniformIn(const CoordBBox& box, uint32_t& colour) const;
    /// Every voxel, sorted by Coord, written in parallel.
    VoxelRecords voxels(int threads = 0) const;

private:
    int32_t mFirstX = 0;
    std::vector<std::vector<SolidRun>> mRows;
    uint64_t mVoxels = 0;
    uint64_t mRuns = 0;
};

/// A value this close to 0.5 is evaluated again, closer: the first look's
/// error, measured against the direct sum, stays below 0.015 on the test
/// meshes (docs/ARCHITECTURE.md).
constexpr double kWindingCloseBand = 0.05;

/// Interior voxels: every voxel whose centre is inside.
///
/// Exact (closed, consistently oriented meshes; `method` Auto or Exact): even-odd
/// parity of the surface crossings of the vertical line through each column
/// of voxel centres.  A centre exactly on a projected edge or vertex is
/// assigned by a top-left rule decided with CGAL's exact orientation
/// predicate, so every crossing counts exactly once and the fill is right for
/// either winding.  Exact refuses (vdbvox::Error naming the holes) meshes that
/// do not bound a volume (checkClosedMesh).
///
/// Winding (any other mesh with Auto, any mesh with Winding): the soup is
/// repaired (orientation.h), and a centre is inside where its generalized
/// winding number (winding_number.h) is >= 0.5.  Between two crossings of a
/// column the winding number changes only continuously (it jumps only across
/// the surface, by exactly 1 through a triangle).  So a column away from
/// feature edges is predicted: w measured below the mesh plus the jumps of
/// its crossings, checked above the mesh and in every long stretch; other
/// columns (and failed predictions) decide each stretch by its two end
/// voxels and its middle one, voxel by voxel only where they disagree (next
/// to holes).  Centres outside the mesh's bounding box are outside without a
/// query (from there the surface fits within a half-space: |w| < 0.5).
///
/// The voxel colour is the colour of the surface crossing below it (above
/// it when none is below).
VoxelRecords voxelizeSolid(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                           int threads = 0, SolidMethod method = SolidMethod::Exact, SolidReport* report = nullptr);

/// The same solid as runs (voxelizeSolid expands these).
SolidRuns voxelizeSolidRuns(const Mesh& mesh, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                            int threads = 0, SolidMethod method = SolidMethod::Exact, SolidReport* report = nullptr);

} // namespace vdbvox
