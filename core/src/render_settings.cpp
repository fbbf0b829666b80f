// render_settings.cpp — mode names, frame set-up and render statistics (host).
#include "vdbvox/render_settings.h"
#include "vdbvox/error.h"
#include "vdbvox/render_kernel.h"
#include "vdbvox/transform.h"

#include <algorithm>
#include <cmath>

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

FrameParams makeFrameParams(const RenderSettings& settings, const Transform& xform)
{
    const Camera& cam = settings.camera;
    VDBVOX_CHECK(cam.width() > 0 && cam.height() > 0, "image size must be positive, got ", cam.width(), "x",
                 cam.height());
    VDBVOX_CHECK(settings.lights.size() <= size_t(kMaxLights), settings.lights.size(), " lights given, but at most ",
                 kMaxLights, " are supported");
    VDBVOX_CHECK(settings.opacityThreshold > 0.0f && settings.opacityThreshold <= 1.0f,
                 "opacity threshold must be in (0, 1], got ", settings.opacityThreshold);
    FrameParams fp;
    fp.rays = cam.rayGenerator(xform);
    // The kernels work in float index space: a camera (or a volume placement
    // from a file) whose index-space coordinates overflow would make every ray
    // NaN.  Refuse it here, once, rather than in the per-step loop.
    auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    VDBVOX_CHECK(finite(fp.rays.origin) && finite(fp.rays.corner) && finite(fp.rays.du) && finite(fp.rays.dv) &&
                     finite(fp.rays.forward) && glm::length(fp.rays.corner) > 0.0f,
                 "the camera cannot be expressed in the volume's index space (voxel size ", xform.voxelSize(),
                 ", origin ", xform.origin().x, ",", xform.origin().y, ",", xform.origin().z,
                 "): its coordinates overflow; the file's placement is unusable or the camera is too far away");
    fp.width = cam.width();
    fp.height = cam.height();
    fp.mode = settings.mode;
    fp.shadows = settings.shadows;
    fp.gradientNormals = settings.gradientNormals;
    fp.ambient = settings.ambient;
    fp.background = settings.background;
    fp.opacityThreshold = settings.opacityThreshold;
    fp.lightCount = int32_t(settings.lights.size());
    const float toIndex = float(1.0 / xform.voxelSize());
    for (size_t i = 0; i < settings.lights.size(); ++i) {
        PointLight l = settings.lights[i];
        l.position = Vec3(xform.worldToIndex(DVec3(l.position)));
        l.radius *= toIndex;
        VDBVOX_CHECK(finite(l.position) && std::isfinite(l.radius), "light ", i + 1,
                     " cannot be expressed in the volume's index space (its coordinates overflow)");
        fp.lights[i] = l;
    }
    return fp;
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
    if (skipGridBytes + brickBytes > 0) {
        s.add("acceleration_ms", accelerationMilliseconds);
        if (skipGridBytes > 0) {
            s.add("skip_grid_bytes", skipGridBytes);
            s.add("skip_grid_cube", skipGridCell);
        }
        if (brickBytes > 0) s.add("brick_bytes", brickBytes);
        if (startDepthBytes > 0) s.add("start_depth_bytes", startDepthBytes);
    } else {
        s.add("acceleration", "off");
    }
    if (device.rfind("cuda", 0) == 0) {
        s.add("device_memory_bytes", deviceBytes);
        s.add("upload_ms", uploadMilliseconds);
    }
    return s;
}

Image stepHeatmap(const RenderResult& result, uint32_t maxSteps)
{
    const int w = result.image.width(), h = result.image.height();
    VDBVOX_CHECK(result.steps.size() == size_t(w) * size_t(h), "no per-pixel steps were kept for the heatmap");
    if (maxSteps == 0) maxSteps = std::max<uint32_t>(1, result.maxSteps);
    // Stops of a perceptually ordered ramp (linear RGB).
    static const Vec3 stops[] = {{0.0f, 0.0f, 0.0f},   {0.05f, 0.05f, 0.6f}, {0.6f, 0.05f, 0.55f},
                                 {0.95f, 0.4f, 0.05f}, {1.0f, 0.9f, 0.1f},   {1.0f, 1.0f, 1.0f}};
    constexpr int kLast = int(sizeof(stops) / sizeof(stops[0])) - 1;
    Image out(w, h);
    for (size_t i = 0; i < result.steps.size(); ++i) {
        const float t = std::min(1.0f, float(result.steps[i]) / float(maxSteps)) * float(kLast);
        const int k = std::min(kLast - 1, int(t));
        const float f = t - float(k);
        out.pixels()[i] = Vec4(stops[k] * (1.0f - f) + stops[k + 1] * f, 1.0f);
    }
    return out;
}

} // namespace vdbvox
