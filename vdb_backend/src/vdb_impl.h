// vdb_impl.h — VdbVolume's private state (OpenVDB grid, NanoVDB copy).
// Runs on: host.  Included only by vdb_backend's sources: it pulls in OpenVDB.
#pragma once

#include "vdbvox/vdb/vdb_volume.h"
#include "vdbvox/volume/normal_field.h"

#include <openvdb/openvdb.h>
#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/HostBuffer.h>

#include <mutex>
#include <string>
#include <vector>

namespace vdbvox {

/// Metadata key and values that mark a grid as ours.  Files since issue 18
/// hold a float `density` (alpha / 255) and a Vec3s `Cd` (linear RGB, each
/// channel / 255), which every OpenVDB client reads (pyopenvdb has no int32
/// grids; Houdini and Blender expect Cd); the 8-bit values come back exactly
/// by rounding.  Older files hold the packed colour in an int32 `colour` grid.
constexpr const char* kEncodingKey = "vdbvox_encoding";
constexpr const char* kEncodingValue = "rgba8 packed in int32: red most significant byte, alpha least; 0 = empty";
constexpr const char* kDensityEncodingValue =
    "rgba8 as float grids: density = alpha / 255, Cd = (red, green, blue) / 255, both on the same voxels";
constexpr const char* kColourGridName = "colour";
constexpr const char* kDensityGridName = "density";
constexpr const char* kCdGridName = "Cd";
/// The transform's exact doubles (the grid's map stores the centre of voxel
/// 0, from which the origin need not come back bit for bit).
constexpr const char* kVoxelSizeKey = "vdbvox_voxel_size";
constexpr const char* kOriginKey = "vdbvox_origin";

struct VdbVolume::Impl {
    openvdb::Int32Grid::Ptr grid;
    CoordBBox extent;
    mutable std::mutex mutex;
    mutable nanovdb::GridHandle<nanovdb::HostBuffer> nano;
    mutable bool nanoStale = true;
    mutable uint64_t nanoStamp = 0; ///< new with every NanoVDB copy (base/content_stamp.h)
    mutable CoordBBox bounds;
    mutable bool boundsStale = true;
    double lastBuildMs = 0.0;
    std::string importNote; ///< how a foreign grid was turned into voxels

    void touched()
    {
        nanoStale = true;
        boundsStale = true;
    }
};

/// Calls openvdb::initialize() once per process.
void initializeOpenVdb();
/// OpenVDB transform for our index space (voxel (i,j,k) spans [i,i+1)^3, so
/// OpenVDB's voxel centre at integer ijk sits at origin + (ijk + 0.5) * size).
openvdb::math::Transform::Ptr toOpenVdbTransform(const Transform& xform);
/// Our transform from an OpenVDB one; throws for non-linear or non-uniform maps.
Transform fromOpenVdbTransform(const openvdb::math::Transform& t, const std::string& where);

/// Voxels from a foreign grid (fog volume or level set) under `options`; a
/// fog takes its colours from `colours` (a Cd grid) where one is given.
/// `note` says how the voxels were made (the density scale, voxels left out).
/// With options.levelSetNormals a level set's band voxels also get their
/// SDF gradient in `normals` (a fog refuses the option: it has no surface).
openvdb::Int32Grid::Ptr importForeignGrid(const openvdb::GridBase::Ptr& grid, const VdbImportOptions& options,
                                          const std::string& where, std::string& note,
                                          const openvdb::Vec3SGrid* colours = nullptr,
                                          std::vector<NormalRecord>* normals = nullptr);

} // namespace vdbvox
