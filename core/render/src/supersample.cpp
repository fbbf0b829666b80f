// supersample.cpp — the larger frame's settings and its box filter (host); see supersample.h.
#include "vdbvox/render/supersample.h"

#include "vdbvox/base/error.h"

#include <chrono>
#include <cmath>

namespace vdbvox {

int supersampleFactor(int samplesPerPixel)
{
    const int k = int(std::lround(std::sqrt(double(std::max(samplesPerPixel, 0)))));
    if (samplesPerPixel < 1 || samplesPerPixel > kMaxSamplesPerPixel || k * k != samplesPerPixel)
        throw UsageError(detail::concat("samples per pixel must be a square from 1 to ", kMaxSamplesPerPixel,
                                        " (1, 4, 9, 16, 25, 36, 49, 64: a k x k grid per pixel), got ",
                                        samplesPerPixel));
    return k;
}

RenderSettings supersampledSettings(const RenderSettings& settings, int k)
{
    RenderSettings large = settings;
    large.samplesPerPixel = 1;
    large.camera.setResolution(settings.camera.width() * k, settings.camera.height() * k);
    return large;
}

RenderResult downsample(RenderResult&& large, int k)
{
    const auto start = std::chrono::steady_clock::now();
    const int w = large.image.width() / k, h = large.image.height() / k;
    VDBVOX_CHECK(w * k == large.image.width() && h * k == large.image.height(),
                 "a supersampled frame must be k times the image (", large.image.width(), "x", large.image.height(),
                 ", k = ", k, ")");
    RenderResult out = std::move(large);
    Image image(w, h);
    std::vector<uint32_t> steps(out.steps.empty() ? 0 : size_t(w) * size_t(h));
    const float weight = 1.0f / float(k * k);
    const int wide = out.image.width();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec4 sum(0.0f);
            uint64_t stepSum = 0;
            for (int j = 0; j < k; ++j)
                for (int i = 0; i < k; ++i) {
                    const size_t at = size_t(y * k + j) * size_t(wide) + size_t(x * k + i);
                    sum += out.image.pixels()[at];
                    if (!steps.empty()) stepSum += out.steps[at];
                }
            image.at(x, y) = sum * weight;
            if (!steps.empty()) steps[size_t(y) * size_t(w) + size_t(x)] = uint32_t((stepSum + k * k / 2) / (k * k));
        }
    out.image = std::move(image);
    out.steps = std::move(steps);
    out.renderMilliseconds +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
}

} // namespace vdbvox
