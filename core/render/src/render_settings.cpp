// render_settings.cpp — mode names and render statistics (host).
#include "vdbvox/render/render_settings.h"
#include "vdbvox/base/error.h"

namespace vdbvox {

RenderMode parseRenderMode(const std::string& name)
{
    if (name == "first") return RenderMode::First;
    if (name == "average") return RenderMode::Average;
    if (name == "mip" || name == "max") return RenderMode::Max;
    if (name == "accumulate") return RenderMode::Accumulate;
    throw UsageError("unknown render mode '" + name + "' (known: first, average, mip, accumulate)");
}

const char* renderModeName(RenderMode mode)
{
    switch (mode) {
    case RenderMode::First: return "first";
    case RenderMode::Average: return "average";
    case RenderMode::Max: return "mip";
    case RenderMode::Accumulate: return "accumulate";
    }
    return "unknown";
}

RaySimd parseRaySimd(const std::string& name)
{
    if (name == "auto") return RaySimd::Auto;
    if (name == "off") return RaySimd::Off;
    if (name == "sse4") return RaySimd::Sse4;
    if (name == "avx2") return RaySimd::Avx2;
    if (name == "avx512") return RaySimd::Avx512;
    throw UsageError("unknown ray SIMD '" + name + "' (known: auto, off, sse4, avx2, avx512)");
}

const char* raySimdName(RaySimd simd)
{
    switch (simd) {
    case RaySimd::Auto: return "auto";
    case RaySimd::Off: return "off";
    case RaySimd::Sse4: return "sse4";
    case RaySimd::Avx2: return "avx2";
    case RaySimd::Avx512: return "avx512";
    }
    return "unknown";
}

Statistics RenderResult::statistics() const
{
    Statistics s;
    s.add("device", device);
    s.add("image", detail::concat(image.width(), "x", image.height()));
    s.add("render_ms", renderMilliseconds);
    s.add("rays", rays);
    s.add("rays_per_second", renderMilliseconds > 0.0 ? double(rays) / (renderMilliseconds * 1e-3) : 0.0);
    s.add("mean_steps_per_ray", rays ? double(totalSteps) / double(rays) : 0.0);
    s.add("max_steps_per_ray", int64_t(maxSteps));
    s.add("threads", threads);
    s.add("traversal", traversal);
    if (skipGridBytes + brickBytes > 0) {
        s.add("acceleration_ms", accelerationMilliseconds);
        s.add("acceleration_reused", accelerationReused);
        if (skipGridBytes > 0) {
            s.add("skip_grid_bytes", skipGridBytes);
            s.add("skip_grid_cube", skipGridCell);
        }
        if (brickBytes > 0) s.add("brick_bytes", brickBytes);
        if (startDepthBytes > 0) s.add("start_depth_bytes", startDepthBytes);
        if (lightClearanceBytes > 0) {
            s.add("light_clearance_bytes", lightClearanceBytes);
            s.add("light_clearance_reused", lightClearanceReused);
            s.add("light_clearance", lightClearanceFine ? "fine" : "coarse");
        }
        if (transmittanceCacheBytes > 0) s.add("transmittance_cache_bytes", transmittanceCacheBytes);
        if (brickNormalBytes > 0) {
            s.add("brick_normal_bytes", brickNormalBytes);
            s.add("brick_bands", brickBands);
        }
    } else {
        s.add("acceleration", "off");
    }
    if (device.rfind("cuda", 0) == 0) {
        s.add("device_memory_bytes", deviceBytes);
        s.add("upload_ms", uploadMilliseconds);
    }
    return s;
}

} // namespace vdbvox
