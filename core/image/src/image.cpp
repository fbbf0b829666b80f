// image.cpp — Image storage and the sRGB transfer functions (host).  File I/O
// is in image_io.cpp, the only translation unit of core that includes
// OpenImageIO, so programs that never write images do not load it.
#include "vdbvox/image/image.h"
#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>

namespace vdbvox {

float linearToSrgb(float v)
{
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float v)
{
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

Image::Image(int width, int height, const Vec4& fill)
{
    VDBVOX_CHECK(width > 0 && height > 0, "image size must be positive, got ", width, "x", height);
    mWidth = width;
    mHeight = height;
    mPixels.assign(size_t(width) * size_t(height), fill);
}

} // namespace vdbvox
