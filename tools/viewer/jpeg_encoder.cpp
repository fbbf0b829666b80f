// viewer/jpeg_encoder.cpp — TurboJPEG compression and decompression (host).
#include "jpeg_encoder.h"

#include "vdbvox/base/error.h"

#include <turbojpeg.h>

#include <memory>

namespace vdbvox::cli {

namespace {

struct HandleCloser {
    void operator()(void* h) const
    {
        if (h) tjDestroy(h);
    }
};
using Handle = std::unique_ptr<void, HandleCloser>;

} // namespace

std::string encodeJpeg(const std::vector<uint8_t>& rgb, int width, int height, int quality)
{
    VDBVOX_CHECK(width > 0 && height > 0 && rgb.size() == size_t(width) * size_t(height) * 3,
                 "encodeJpeg: ", rgb.size(), " bytes for a ", width, "x", height, " RGB image");
    Handle h(tjInitCompress());
    if (!h) throw Error("JPEG encoder: cannot start TurboJPEG");
    unsigned char* out = nullptr;
    unsigned long size = 0;
    if (tjCompress2(h.get(), rgb.data(), width, 0, height, TJPF_RGB, &out, &size, TJSAMP_420, quality,
                    TJFLAG_FASTDCT) != 0) {
        const std::string why = tjGetErrorStr2(h.get());
        tjFree(out);
        throw Error("JPEG encoder: " + why);
    }
    std::string jpeg(reinterpret_cast<const char*>(out), size_t(size));
    tjFree(out);
    return jpeg;
}

bool decodeJpeg(const std::string& jpeg, std::vector<uint8_t>& rgb, int& width, int& height)
{
    Handle h(tjInitDecompress());
    if (!h) return false;
    int subsampling = 0, colourspace = 0;
    auto* data = reinterpret_cast<const unsigned char*>(jpeg.data());
    if (tjDecompressHeader3(h.get(), data, (unsigned long)jpeg.size(), &width, &height, &subsampling, &colourspace) !=
        0)
        return false;
    rgb.resize(size_t(width) * size_t(height) * 3);
    return tjDecompress2(h.get(), data, (unsigned long)jpeg.size(), rgb.data(), width, 0, height, TJPF_RGB, 0) == 0;
}

} // namespace vdbvox::cli
