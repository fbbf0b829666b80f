// render/framing.h — a camera and a light placed for a box, when the user
// gives none.
//
// Runs on: host.  Pure functions.  The box is in world units; a Volume's is
// Volume::worldBounds(), a mesh's its vertices' bounds.
#pragma once

#include "vdbvox/base/transform.h"
#include "vdbvox/render/camera.h"
#include "vdbvox/render/light.h"

namespace vdbvox {

/// A camera looking at the box's centre from the +Z/+Y/+X octant, the whole
/// box (its bounding sphere) inside the horizontal and vertical fields of view.
Camera autoFrameCamera(const WorldBox& box, int width, int height, double hfovDegrees = 45.0);
/// A white light above and to the side of the camera, scaled to the box.
PointLight autoLight(const WorldBox& box, const Camera& camera);

} // namespace vdbvox
