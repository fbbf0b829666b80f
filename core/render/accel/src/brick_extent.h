// render/accel/src/brick_extent.h — where in an 8^3 occupancy brick the
// voxels are, for the start-depth refinements of the views with bricks
// (the octree's and the DAG's).  Runs on: host.
#pragma once

#include "vdbvox/base/math.h"

#include <cstdint>

namespace vdbvox {

/// For a cube that holds a brick (8 words, word z holding bit x + 8y): the
/// tight box of its voxels (corner-relative, inclusive) and the nearest of
/// them, as a squared distance from the eye to the voxel grown by `grow`.
/// False when the brick has no voxel.
bool brickExtent(const uint64_t* words, const DVec3& corner, const DVec3& eye, double grow, int32_t lo[3],
                 int32_t hi[3], double& nearest2);

} // namespace vdbvox
