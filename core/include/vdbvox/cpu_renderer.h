// cpu_renderer.h — the CPU reference renderer: the shared kernel body over
// image tiles scheduled by TBB.
//
// Runs on: host.  render() is const and may be called from several threads at
// once; each call uses its own TBB arena of settings.threads workers.
#pragma once

#include "vdbvox/render_settings.h"
#include "vdbvox/views/volume_view.h"

namespace vdbvox {

class Transform;
class Volume;

class CpuRenderer {
public:
    /// Renders `volume` through its view.  Throws vdbvox::Error on bad settings.
    RenderResult render(const Volume& volume, const RenderSettings& settings) const;
    /// Renders a given view (e.g. an octree view at a level of detail) whose
    /// index space `xform` maps to the world.
    RenderResult render(const VolumeView& view, const Transform& xform, const RenderSettings& settings) const;
};

/// A camera framing `volume`'s active bounds: looking at their centre from the
/// +Z/+Y/+X octant, the whole box inside the horizontal and vertical fields of view.
Camera autoFrameCamera(const Volume& volume, int width, int height, double hfovDegrees = 45.0);
/// The same framing for a world box [lo, hi].
Camera autoFrameCamera(const DVec3& lo, const DVec3& hi, int width, int height, double hfovDegrees = 45.0);
/// A light above and to the side of the camera, scaled to the volume.
PointLight autoLight(const Volume& volume, const Camera& camera);
PointLight autoLight(const DVec3& lo, const DVec3& hi, const Camera& camera);
/// World box of the volume's active voxels (its extent when empty).
void worldBoundsOf(const Volume& volume, DVec3& lo, DVec3& hi);

} // namespace vdbvox
