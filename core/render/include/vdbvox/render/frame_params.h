// frame_params.h — what a render kernel knows about one frame, and how the
// host makes it from the user's settings.
//
// FrameParams runs on host and device: trivially copyable, in the volume's
// index space (a kernel never sees the world transform), passed by value to
// every kernel launch.  makeFrameParams() runs on the host, once per frame,
// for the CPU and the CUDA renderer alike.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"
#include "vdbvox/base/ray_generator.h"
#include "vdbvox/render/light.h"
#include "vdbvox/render/render_settings.h"
#include "vdbvox/views/brick_band.h"
#include "vdbvox/views/light_clearance.h"
#include "vdbvox/views/normal_view.h"
#include "vdbvox/views/skip_grid.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

class Transform;

/// Most point lights one frame may use (FrameParams stays a fixed-size value).
constexpr int kMaxLights = 8;

/// Everything a kernel needs for one frame; trivially copyable, index space.
struct FrameParams {
    RayGenerator rays;
    int32_t width = 0;
    int32_t height = 0;
    RenderMode mode = RenderMode::First;
    bool shadows = false;
    bool gradientNormals = false;
    /// Stored normals: host memory for the CPU, the device copy on CUDA.
    NormalView normals;
    int32_t lightCount = 0;
    PointLight lights[kMaxLights];
    Vec3 ambient{0.0f};
    Vec4 background{0.0f};
    float opacityThreshold = 0.99f;
    /// Empty-space jumps for primary rays; disabled (no grid) unless the
    /// renderer built one for this frame's view.
    SkipGridView skip;
    /// Accumulate with shadows: each voxel's transmittance towards each
    /// light, memoized for the frame (TransmittanceCache, render_kernel.h).
    /// Null: every sample marches its own shadow rays (the CUDA renderer,
    /// --no-acceleration, or a box too large to cache).
    uint32_t* transmittance = nullptr;
    /// First hit with shadows: per light (lightCount of them), how far
    /// short of the light its shadow rays may stop (views/light_clearance.h).
    /// Host memory; null: every shadow ray walks to its light (the CUDA
    /// renderer, --no-acceleration, other modes).
    const LightClearanceView* lightClearance = nullptr;
    /// First hit with stored contours through a brick grid: per brick id of
    /// the view's grid, its band (views/brick_band.h), which the contour
    /// walks (primary and shadow rays) skip to.  Host memory; null: every
    /// voxel in turn (the CUDA renderer, other grids and modes).
    const BrickBand* brickBands = nullptr;
    int32_t shadowBlock = 1; ///< RenderSettings::shadowBlock; cache slots are per block
    Coord cacheOrigin;       ///< index of the cache's first block (in blocks)
    int32_t cacheDim[3] = {0, 0, 0};
};
static_assert(std::is_trivially_copyable_v<FrameParams>);

/// Converts world-space settings into a frame in the index space of `xform`.
/// Throws vdbvox::Error for more than kMaxLights lights, an empty image, an
/// opacity threshold outside (0, 1], or a camera or light whose index-space
/// coordinates overflow.
FrameParams makeFrameParams(const RenderSettings& settings, const Transform& xform);

} // namespace vdbvox
