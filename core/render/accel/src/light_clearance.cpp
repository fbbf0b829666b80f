// light_clearance.cpp — a light's clearance map from a start-depth map of a
// camera at the light (host).
#include "vdbvox/render/accel/light_clearance.h"

#include "vdbvox/base/ray_generator.h"

#include <cmath>
#include <new>

namespace vdbvox {

LightClearanceMap LightClearanceMap::build(const SkipGridView& grid, const Vec3& lo, const Vec3& hi, const Vec3& light,
                                           const CubeRefinement* refinement, Detail detail)
{
    LightClearanceMap map;
    map.mDetail = detail;
    if (!grid.enabled() || !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return map;
    const DVec3 centre = (DVec3(lo) + DVec3(hi)) * 0.5;
    const double radius = glm::length(DVec3(hi) - DVec3(lo)) * 0.5;
    const DVec3 eye(light);
    const double distance = glm::length(centre - eye);
    // Outside the bounding sphere with some room: the cone's half angle stays below ~80 degrees.
    if (!(distance > radius * 1.02 + 1.0)) return map;
    const DVec3 forward = (centre - eye) / distance;
    // Widened by a percent: points at the sphere's rim project inside the image, not onto its edge.
    const double halfTan = 1.01 * radius / std::sqrt(distance * distance - radius * radius);
    // Any axis not along `forward` spans the image plane with it.
    const DVec3 hint = std::fabs(forward.z) < 0.9 ? DVec3(0.0, 0.0, 1.0) : DVec3(1.0, 0.0, 0.0);
    const DVec3 right = glm::normalize(glm::cross(forward, hint));
    const DVec3 up = glm::cross(right, forward);
    const int size = imageSize(detail);
    RayGenerator rays;
    rays.origin = light;
    rays.du = Vec3(right * (2.0 * halfTan / size));
    rays.dv = Vec3(-up * (2.0 * halfTan / size));
    rays.corner = Vec3(forward - right * halfTan + up * halfTan);
    rays.forward = Vec3(forward);
    // Areas: the kernels look a hit point up by the pixel it rounds to.
    const StartDepthMap depths = StartDepthMap::build(
        grid, lo, hi, rays, size, size, refinement, StartDepthMap::Coverage::Areas,
        detail == Detail::Fine ? StartDepthMap::Detail::Parts : StartDepthMap::Detail::Octants, kMaxGrowthVoxels);
    if (!depths.enabled()) return map;

    // The projection StartDepthMap's splats use, in the kernels' floats.
    LightClearanceView& v = map.mView;
    v.blocksX = depths.blocksX();
    v.blocksY = depths.blocksY();
    v.tilesX = (v.blocksX + LightClearanceView::kTile - 1) / LightClearanceView::kTile;
    v.width = v.height = size;
    v.log2Block = StartDepthMap::kLog2Block;
    v.projection = PixelProjection<float>::from(PixelProjection<double>::of(rays));

    // The blocks regrouped into tiles; a padding block knows nothing (0).
    const int tilesY = (v.blocksY + LightClearanceView::kTile - 1) / LightClearanceView::kTile;
    map.mTileFloats = size_t(v.tilesX) * size_t(tilesY) * LightClearanceView::kTile * LightClearanceView::kTile;
    map.mTiles.reset(new (std::align_val_t(64)) float[map.mTileFloats]()); // zeros
    const float* rows = depths.depths();
    for (int32_t by = 0; by < v.blocksY; ++by)
        for (int32_t bx = 0; bx < v.blocksX; ++bx)
            map.mTiles[v.indexOf(bx, by)] = rows[size_t(by) * size_t(v.blocksX) + size_t(bx)];
    return map;
}

void LightClearanceMap::AlignedDelete::operator()(float* p) const
{
    ::operator delete[](p, std::align_val_t(64));
}

LightClearanceView LightClearanceMap::view() const
{
    LightClearanceView v = mView;
    v.depth = mTiles.get();
    return v;
}

} // namespace vdbvox
