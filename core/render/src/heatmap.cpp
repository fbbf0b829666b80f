// heatmap.cpp — the per-pixel cost image (host).
#include "vdbvox/render/heatmap.h"
#include "vdbvox/base/error.h"

#include <algorithm>

namespace vdbvox {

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
