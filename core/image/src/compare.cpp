// compare.cpp — PSNR and differing pixels in encoded 8-bit values (host).
#include "vdbvox/image/compare.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace vdbvox {

int encodedLevel(float v, bool colour)
{
    const float c = std::clamp(v, 0.0f, 1.0f);
    return int(std::lround((colour ? linearToSrgb(c) : c) * 255.0f));
}

ImageDifference compareImages(const Image& a, const Image& b, int tolerance)
{
    VDBVOX_CHECK(a.width() == b.width() && a.height() == b.height(), "images of different sizes cannot be compared (",
                 a.width(), "x", a.height(), " and ", b.width(), "x", b.height(), ")");
    ImageDifference d;
    double sum = 0.0, bothSum = 0.0;
    size_t differing = 0, both = 0, one = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i) {
        const Vec4 &p = a.pixels()[i], &q = b.pixels()[i];
        const bool coversA = encodedLevel(p.w, false) > 0, coversB = encodedLevel(q.w, false) > 0;
        int worst = 0;
        double pixelSum = 0.0;
        for (int c = 0; c < 4; ++c) {
            const int e = std::abs(encodedLevel(p[c], c < 3) - encodedLevel(q[c], c < 3));
            if (c < 3) pixelSum += double(e) * double(e);
            worst = std::max(worst, e);
        }
        sum += pixelSum;
        if (coversA && coversB) {
            bothSum += pixelSum;
            ++both;
        } else if (coversA != coversB) {
            ++one;
        }
        differing += worst != 0 ? 1 : 0;
        d.pixelsBeyondTolerance += worst > tolerance ? 1 : 0;
        d.largestDifference = std::max(d.largestDifference, worst);
    }
    const double n = double(a.pixels().size());
    auto psnr = [](double squares, double samples) {
        const double mse = samples > 0.0 ? squares / samples : 0.0;
        return mse == 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / mse);
    };
    d.psnr = psnr(sum, 3.0 * n);
    d.shadingPsnr = psnr(bothSum, 3.0 * double(both));
    d.differingFraction = n > 0.0 ? double(differing) / n : 0.0;
    d.bothCoveredFraction = n > 0.0 ? double(both) / n : 0.0;
    d.silhouetteFraction = n > 0.0 ? double(one) / n : 0.0;
    return d;
}

} // namespace vdbvox
