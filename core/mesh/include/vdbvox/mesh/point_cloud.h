// mesh/point_cloud.h — point clouds (a Mesh with vertices and no faces) as
// voxels: the occupied voxels, or the solid their oriented surface bounds.
//
// Runs on: host (TBB).  Pure functions of their inputs.
//
// The solid uses the point form of the fast winding number (Barill et al.
// 2018): each point is a dipole of its normal times the surface area it
// stands for, estimated from its k nearest neighbours as pi r_k^2 / k (the
// disc holding its k neighbours, shared among them).  A cloud without
// normals has no inside and is refused.
#pragma once

#include "vdbvox/mesh/solid_voxelizer.h"

#include <vector>

namespace vdbvox {

/// Every voxel holding at least one point, coloured with the mean colour of
/// its points (kDefaultMeshColour without vertex colours); sorted by Coord.
VoxelRecords voxelizePoints(const Mesh& cloud, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                            int threads = 0);

/// The occupied voxels and every voxel whose centre has winding number >= 0.5
/// (the stretches between occupied voxels decided as in solid_voxelizer.h's
/// careful way).  Throws for clouds without normals, with a zero normal, or
/// with fewer than 4 points.
VoxelRecords voxelizePointsSolid(const Mesh& cloud, const GridPlacement& placement, VoxelizeStats* stats = nullptr,
                                 int threads = 0, SolidReport* report = nullptr);

/// Surface area per point: pi r_k^2 / k with r_k the distance to the k-th
/// nearest other point.
std::vector<double> pointAreas(const std::vector<DVec3>& points, int k = 8, int threads = 0);

} // namespace vdbvox
