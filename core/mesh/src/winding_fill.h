// winding_fill.h — private to the mesh concern: the fill shared by the
// winding paths of meshes and of point clouds.  Runs on: host (TBB).
//
// A column of voxels is cut into stretches by its boundaries (the heights
// where a mesh crosses it, or the voxels a point cloud occupies).  Off the
// surface the winding number is continuous, and through a triangle it jumps
// by exactly 1, so two ways decide a column:
//  - Predicted (mesh columns away from feature edges): stretch k is inside
//    when J_k, the sum of the crossings' jumps below it, is >= 1.  This is
//    exact for closed surfaces; next to holes the continuous part of w can
//    reach 0.5 (a hole's "film").  So a column is predicted only when its
//    jumps sum to 0 and no lattice column near it (every second column in x
//    and y, which measures w in the middle of each long stretch) found w
//    farther than kPredictionSlack from J_k.  No query of its own.
//  - Careful (every other column): a stretch's first, last and middle voxels
//    decide it, and where two disagree, bisection finds where w crosses 0.5
//    (one crossing per half is assumed: a film folded twice within half a
//    stretch would be missed).
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/mesh/winding_number.h"
#include "vdbvox/volume/volume.h"

#include <tbb/task_arena.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace vdbvox {

struct SolidReport;

struct StretchBoundary {
    int32_t z;       ///< crossing: the first voxel above it; occupied: the voxel itself
    uint32_t colour; ///< packed Rgba8 for the voxels above it (and for the occupied voxel)
    bool occupied;   ///< a solid voxel of its own that ends the stretch below and starts the one above
    int8_t jump;     ///< the winding number's change going up through it (0: unknown)
};

/// A predicted column's checks may differ from the prediction by this much
/// (the hierarchy at beta 1 is within ~2e-2, the continuous part of w away
/// from feature edges far less).
constexpr double kPredictionSlack = 0.25;

struct WindingCounters {
    uint64_t evaluations = 0;         ///< queries, all tiers
    uint64_t close = 0;               ///< re-evaluated at kWindingCloseBeta
    uint64_t undecided = 0;           ///< still within kWindingUndecided of 0.5 there
    uint64_t stretches = 0;           ///< stretches decided (ones with a centre in the bounding box)
    uint64_t voxelByVoxel = 0;        ///< stretches whose samples disagreed (bisected)
    uint64_t predictedColumns = 0;    ///< columns decided by prediction
    uint64_t mispredictedColumns = 0; ///< columns decided the careful way
    void add(const WindingCounters& o);
    /// Into the report's counters (solid_voxelizer.h).
    void reportTo(SolidReport& report) const;
};

/// The hierarchy's beta for predicted columns' checks (worst error measured
/// ~0.14 on the bunny and the armadillo, inside kPredictionSlack) and for
/// decisions (worst ~0.015, inside kWindingCloseBand).
constexpr double kWindingCheckBeta = 1.0;
constexpr double kWindingDecideBeta = 1.5;

/// A first look at kWindingCheckBeta decides a point this far from 0.5 (its
/// worst error, 0.14, with room to spare).
constexpr double kWindingFirstBand = 0.25;

/// The closer look within kWindingCloseBand of 0.5 (worst error ~3e-3), and
/// the distance from 0.5 under which a value counts as undecided (either
/// side is within the approximation's error of the film).
constexpr double kWindingCloseBeta = 2.5;
constexpr double kWindingUndecided = 0.01;

/// Inside by the winding number at q (the tree's coordinates): beta
/// kWindingCheckBeta; within kWindingFirstBand of 0.5 kWindingDecideBeta;
/// within kWindingCloseBand of 0.5 kWindingCloseBeta.
bool windingInside(const WindingNumber& tree, const DVec3& q, WindingCounters& counters);

struct WindingFillResult {
    SolidRuns runs;
    WindingCounters counters;
};

/// The solid of `extent`: `treeFrame` maps index-space points to the tree's
/// coordinates (identity for a tree built in index space; the grid's
/// transform for one in world space).  boundaries(x, y, out) appends a column's
/// boundaries in rising z; predictable(x, y) says whether the column may be
/// predicted (its boundaries carry jumps and no feature edge is near).
/// Centres outside [lo, hi] (index space, the surface's box) are outside
/// without a query.
WindingFillResult fillByWinding(const WindingNumber& tree, const Transform& treeFrame, const CoordBBox& extent,
                                const DVec3& lo, const DVec3& hi,
                                const std::function<void(int32_t, int32_t, std::vector<StretchBoundary>&)>& boundaries,
                                const std::function<bool(int32_t, int32_t)>& predictable, tbb::task_arena& arena);

} // namespace vdbvox
