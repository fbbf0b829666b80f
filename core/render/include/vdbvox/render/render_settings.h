// render_settings.h — what the user asks a renderer for, and what it returns.
//
// Runs on: host.  Shared by the CPU and CUDA renderers; FrameParams
// (frame_params.h) is the device-side digest of these settings.
#pragma once

#include "vdbvox/render/camera.h"
#include "vdbvox/image/image.h"
#include "vdbvox/render/light.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/views/normal_view.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbvox {

/// How samples along a ray are composited (thesis 1.6.1.1).
enum class RenderMode : uint8_t {
    First,      ///< first non-empty voxel, Lambert-shaded (surface image)
    Average,    ///< path-length-weighted mean colour over the volume's bounds (X-ray)
    Max,        ///< maximum intensity projection: the sample of largest luminance x alpha, at its opacity
    Accumulate, ///< front-to-back alpha compositing with early termination; with shadows,
                ///< each sample is lit by the transmittance towards every light
};
/// Parses "first", "average", "mip"/"max", "accumulate"; throws UsageError.
RenderMode parseRenderMode(const std::string& name);
const char* renderModeName(RenderMode mode);

/// How the CPU renderer walks first-hit rays through brick grids (the
/// octree, DAG and NanoVDB views with their frame acceleration): one ray at a
/// time, or in SIMD lanes (render/src/packet_march.h: sixteen with AVX-512,
/// eight with AVX2, four with the build's x86-64-v2 SSE4.2).  The images are
/// the same bit for bit; Auto takes the widest of AVX-512 and AVX2 the CPU
/// has, else single rays (the SSE4.2 lanes are slower than those, measured).
enum class RaySimd : uint8_t { Auto, Off, Sse4, Avx2, Avx512 };
/// Parses "auto", "off", "sse4", "avx2", "avx512"; throws UsageError.
RaySimd parseRaySimd(const std::string& name);
const char* raySimdName(RaySimd simd);

struct RenderSettings {
    Camera camera;
    std::vector<PointLight> lights; ///< world space
    RenderMode mode = RenderMode::First;
    bool shadows = false;
    bool gradientNormals = false; ///< smooth normals from neighbour occupancy instead of the cube face
    /// Stored per-voxel normals (Volume::normals()->view()): where enabled,
    /// a voxel that has one is shaded with it, the others as set above.  The
    /// caller keeps the field alive for the render; disabled by default.
    NormalView storedNormals;
    Vec3 ambient{0.15f, 0.15f, 0.15f};
    Vec4 background{0.0f, 0.0f, 0.0f, 0.0f};
    float opacityThreshold = 0.99f; ///< accumulate: stop once opacity reaches it
    int samplesPerPixel = 1;        ///< k^2 stratified samples per pixel (supersample.h)
    /// Accumulate with shadows: light is evaluated once per block of this
    /// many voxels a side (1: every voxel, exact; 2 or 4: 8x or 64x fewer
    /// shadow rays, the light of a block's centre for all its voxels).
    int shadowBlock = 1;
    int threads = 0;     ///< 0: all hardware threads
    int tileSize = 16;   ///< CPU tile edge in pixels
    int blockWidth = 16; ///< CUDA thread-block shape in pixels
    int blockHeight = 8;
    bool keepStepImage = false; ///< fill RenderResult::steps (for heatmaps)
    /// Per-frame render acceleration derived from the structure, for the views
    /// that offer it (render/accel/view_acceleration.h): the empty-space skip
    /// grid and start-depth map, and for the octree occupancy bricks and the
    /// cube table.  The image is the same either way; off measures the
    /// structure's own walk.
    bool acceleration = true;
    /// CPU first-hit walks: single rays or SIMD packets (same image).
    /// Asking for AVX2 on a CPU without it is an error, never a fallback.
    RaySimd simd = RaySimd::Auto;
};

struct RenderResult {
    Image image;
    std::vector<uint32_t> steps; ///< per-pixel traversal steps (if requested)
    double renderMilliseconds = 0.0;
    uint64_t rays = 0;
    uint64_t totalSteps = 0;
    uint32_t maxSteps = 0;
    int threads = 0;
    std::string device = "cpu";
    /// How first-hit rays were walked: "packets of 8, avx2", "packets of 4,
    /// sse4" or "single rays" (every other mode, view or device).
    std::string traversal = "single rays";
    // GPU runs only: bytes of device memory the frame used, and the upload
    // time (reported apart from the render time, which excludes it).
    uint64_t deviceBytes = 0;
    double uploadMilliseconds = 0.0;
    // The frame's acceleration (RenderSettings::acceleration; 0 bytes: none
    // was used); its build time is part of renderMilliseconds and also
    // reported on its own.  The skip grid and the bricks and tables are
    // reused from an earlier frame of the same content when the cache has
    // them (render/accel/acceleration_cache.h): then only the start depths
    // (and the lights' clearance maps) were built.
    uint64_t skipGridBytes = 0;
    int skipGridCell = 0;
    uint64_t brickBytes = 0;              ///< octree occupancy bricks and cube table (render/accel)
    uint64_t startDepthBytes = 0;         ///< per-block start depths (start_depth.h)
    uint64_t lightClearanceBytes = 0;     ///< first hit with shadows: the lights' clearance maps (light_clearance.h)
    uint64_t transmittanceCacheBytes = 0; ///< accumulate with shadows: per-voxel light memo (render_kernel.h)
    /// First hit with stored normals through a brick grid: the bricks' normal
    /// bricks and bands (render/accel/brick_normals.h).
    uint64_t brickNormalBytes = 0;
    /// How many of the grid's bricks the contour walks skip through by their
    /// band (views/brick_band.h).
    uint64_t brickBands = 0;
    double accelerationMilliseconds = 0.0;
    bool accelerationReused = false;
    bool lightClearanceReused = false; ///< a light's clearance map came from the cache
    bool lightClearanceFine = false;   ///< a light's clearance map is the fine one (a still light's)

    /// render_ms, rays, rays_per_second, mean/max steps, threads, device (+ GPU memory).
    Statistics statistics() const;
};

} // namespace vdbvox
