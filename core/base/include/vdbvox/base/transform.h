// transform.h — the map between index space (voxels) and world space.
//
// Runs on: host (double precision); the renderers convert cameras and lights
// into index space once per frame, so kernels never need it.
// world = origin + index * voxelSize; voxel (i,j,k) spans [i,i+1)^3 in index
// space, so its centre is at index (i+0.5, j+0.5, k+0.5).  Voxels are cubes:
// one uniform voxel size.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"

namespace vdbvox {

/// An axis-aligned box in world units.
struct WorldBox {
    DVec3 lo{0.0};
    DVec3 hi{0.0};

    DVec3 centre() const { return (lo + hi) * 0.5; }
    DVec3 size() const { return hi - lo; }
};

class Transform {
public:
    Transform() = default;
    Transform(double voxelSize, const DVec3& origin) : mVoxelSize(voxelSize), mOrigin(origin) {}

    /// A transform whose grid of res^3 voxels exactly covers the world box [lo, hi]
    /// along its longest axis (shorter axes are centred).
    static Transform fitting(const DVec3& lo, const DVec3& hi, int res);

    double voxelSize() const { return mVoxelSize; }
    const DVec3& origin() const { return mOrigin; }

    DVec3 indexToWorld(const DVec3& index) const { return mOrigin + index * mVoxelSize; }
    DVec3 worldToIndex(const DVec3& world) const { return (world - mOrigin) / mVoxelSize; }
    /// World position of a voxel's centre.
    DVec3 voxelCenter(const Coord& c) const { return indexToWorld(DVec3(c.x + 0.5, c.y + 0.5, c.z + 0.5)); }
    /// World-space box of an inclusive index box (outer faces of its voxels).
    WorldBox worldBox(const CoordBBox& box) const
    {
        return {indexToWorld(DVec3(box.min.x, box.min.y, box.min.z)),
                indexToWorld(DVec3(box.max.x + 1.0, box.max.y + 1.0, box.max.z + 1.0))};
    }
    void worldBounds(const CoordBBox& box, DVec3& lo, DVec3& hi) const
    {
        const WorldBox w = worldBox(box);
        lo = w.lo;
        hi = w.hi;
    }

    bool operator==(const Transform& o) const { return mVoxelSize == o.mVoxelSize && mOrigin == o.mOrigin; }

private:
    double mVoxelSize = 1.0;
    DVec3 mOrigin{0.0};
};

} // namespace vdbvox
