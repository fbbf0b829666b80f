// image_io.cpp — Image file I/O (host): the format follows the extension;
// 8-bit formats are sRGB-encoded, float formats linear; writes are atomic
// (temporary sibling, renamed).  The files themselves are read and written by
// the OpenImageIO plugin behind image_codec.h, loaded on first use.
#include "image_codec.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

namespace vdbvox {

namespace {

bool isFloatFormat(const std::string& ext)
{
    return ext == ".exr" || ext == ".hdr";
}
bool hasNoAlpha(const std::string& ext)
{
    return ext == ".jpg" || ext == ".jpeg";
}

constexpr const char* kPluginName = "libvdbvox_image_io.so";

/// Where the plugin may be: $VDBVOX_IMAGE_PLUGIN alone when it is set (an
/// explicit choice); else beside the executable (the build's bin/), in an
/// installed tree's lib/vdbvox/, beside the shared object holding this code
/// (the Python module), and where this build made it (for the test and
/// benchmark programs in other build folders).
std::vector<std::string> pluginCandidates()
{
    if (const char* env = std::getenv("VDBVOX_IMAGE_PLUGIN"); env && *env) return {env};
    std::vector<std::string> paths;
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        const std::filesystem::path dir = std::filesystem::path(std::string(exe, size_t(n))).parent_path();
        paths.push_back((dir / kPluginName).string());
        paths.push_back((dir / ".." / "lib" / "vdbvox" / kPluginName).string());
    }
    // Beside the shared object this code is linked into: the Python
    // extension module, whose package folder holds the plugin too.
    Dl_info self{};
    if (dladdr(reinterpret_cast<void*>(&pluginCandidates), &self) && self.dli_fname) {
        const std::filesystem::path dir = std::filesystem::path(self.dli_fname).parent_path();
        const std::string beside = (dir / kPluginName).string();
        if (std::find(paths.begin(), paths.end(), beside) == paths.end()) paths.push_back(beside);
    }
#ifdef VDBVOX_IMAGE_PLUGIN_BUILD_PATH
    paths.emplace_back(VDBVOX_IMAGE_PLUGIN_BUILD_PATH);
#endif
    return paths;
}

const image_codec::Api* loadCodec()
{
    std::string tried;
    for (const std::string& path : pluginCandidates()) {
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) {
            tried += "\n  " + path + ": no such file";
            continue;
        }
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            tried += "\n  " + path + ": " + dlerror();
            continue;
        }
        using Entry = const image_codec::Api* (*)();
        const auto entry = reinterpret_cast<Entry>(dlsym(handle, "vdbvox_image_codec"));
        const image_codec::Api* api = entry ? entry() : nullptr;
        if (api && api->version == image_codec::kVersion) return api; // stays loaded for the process
        tried += "\n  " + path + ": not a vdbvox image plugin of version " + std::to_string(image_codec::kVersion);
        dlclose(handle);
    }
    throw Error(std::string("image files are read and written by the plugin ") + kPluginName +
                ", which could not be loaded:" + tried + "\n(set VDBVOX_IMAGE_PLUGIN to its path)");
}

/// The plugin, loaded on the first image operation (thread-safe; a failed
/// load throws and is retried by the next call).
const image_codec::Api& codec()
{
    static const image_codec::Api* const api = loadCodec();
    return *api;
}

/// Throws "<path>: <what>" when a plugin call reports an error.
void check(const std::string& result, const std::string& path, const char* what)
{
    if (!result.empty()) throw Error(path + ": " + what + ": " + result);
}

image_codec::FileInfo fileInfo(const std::string& path)
{
    image_codec::FileInfo info;
    check(codec().info(path, &info), path, "cannot read image");
    VDBVOX_CHECK(info.width > 0 && info.height > 0 && info.channels > 0, path, ": image has no pixels");
    return info;
}

} // namespace

void Image::checkWritablePath(const std::string& path)
{
    const std::string ext = lowerExtension(path);
    VDBVOX_CHECK(!ext.empty(), path,
                 ": no file extension to choose an image format from "
                 "(use .png, .exr, .tif or .jpg)");
    checkWritable(path);
    VDBVOX_CHECK(codec().canWrite(path).empty(), path, ": OpenImageIO cannot write '", ext,
                 "' files (use .png, .exr, .tif or .jpg)");
}

void Image::write(const std::string& path) const
{
    VDBVOX_CHECK(mWidth > 0 && mHeight > 0, path, ": cannot write an empty image");
    const std::string ext = lowerExtension(path);
    VDBVOX_CHECK(!ext.empty(), path,
                 ": no file extension to choose an image format from "
                 "(use .png, .exr, .tif or .jpg)");
    checkWritable(path);
    const std::string cannot = codec().canWrite(path);
    VDBVOX_CHECK(cannot.empty(), path, ": OpenImageIO cannot write '", ext, "' files (", cannot, ")");

    image_codec::Pixels px;
    px.width = mWidth;
    px.height = mHeight;
    px.channels = hasNoAlpha(ext) ? 3 : 4;
    px.isFloat = isFloatFormat(ext);
    const int channels = px.channels;
    std::vector<float> floats;
    std::vector<uint8_t> bytes;
    if (px.isFloat) {
        floats.resize(size_t(mWidth) * mHeight * channels);
        for (size_t i = 0; i < mPixels.size(); ++i)
            for (int c = 0; c < channels; ++c) floats[i * channels + c] = mPixels[i][c];
        px.data = floats.data();
    } else {
        bytes.resize(size_t(mWidth) * mHeight * channels);
        for (size_t i = 0; i < mPixels.size(); ++i) {
            for (int c = 0; c < channels; ++c) {
                const float v = c < 3 ? linearToSrgb(mPixels[i][c]) : std::clamp(mPixels[i][c], 0.0f, 1.0f);
                bytes[i * channels + c] = uint8_t(std::lround(v * 255.0f));
            }
        }
        px.data = bytes.data();
    }
    const std::string temp = temporarySiblingPath(path);
    const std::string result = codec().write(path, temp, px);
    if (!result.empty()) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw Error(path + ": writing the image failed: " + result);
    }
    replaceFile(temp, path);
}

void Image::dimensions(const std::string& path, int& width, int& height)
{
    const image_codec::FileInfo info = fileInfo(path);
    width = info.width;
    height = info.height;
}

int Image::frameCount(const std::string& path)
{
    return fileInfo(path).frames;
}

struct AnimatedGifWriter::Impl {
    void* gif = nullptr; ///< the plugin's writer
};

AnimatedGifWriter::AnimatedGifWriter(const std::string& path, int width, int height, int framesPerSecond)
    : mImpl(std::make_unique<Impl>()), mPath(path), mWidth(width), mHeight(height)
{
    VDBVOX_CHECK(lowerExtension(path) == ".gif", path, ": an animation is written as .gif");
    VDBVOX_CHECK(width > 0 && height > 0 && framesPerSecond > 0 && framesPerSecond <= 100, path,
                 ": bad animation size or frame rate");
    checkWritable(path);
    mTemp = temporarySiblingPath(path);
    check(codec().gifOpen(path, mTemp, width, height, framesPerSecond, &mImpl->gif), path, "cannot write an animation");
}

AnimatedGifWriter::~AnimatedGifWriter()
{
    if (mDone) return;
    if (mImpl->gif) codec().gifDiscard(mImpl->gif);
    std::error_code ec;
    std::filesystem::remove(mTemp, ec);
}

void AnimatedGifWriter::add(const Image& frame)
{
    VDBVOX_CHECK(!mDone, mPath, ": frame added after finish()");
    VDBVOX_CHECK(frame.width() == mWidth && frame.height() == mHeight, mPath, ": frame ", mFrames, " is ",
                 frame.width(), "x", frame.height(), ", the animation ", mWidth, "x", mHeight);
    std::vector<uint8_t> rgb(size_t(mWidth) * mHeight * 3);
    const auto& px = frame.pixels();
    for (size_t i = 0; i < px.size(); ++i)
        for (int c = 0; c < 3; ++c) // premultiplied colour over black
            rgb[i * 3 + c] = uint8_t(std::lround(linearToSrgb(std::clamp(px[i][c], 0.0f, 1.0f)) * 255.0f));
    const std::string result = codec().gifAppend(mImpl->gif, rgb.data());
    VDBVOX_CHECK(result.empty(), mPath, ": writing frame ", mFrames, " failed: ", result);
    ++mFrames;
}

void AnimatedGifWriter::finish()
{
    VDBVOX_CHECK(mFrames > 0, mPath, ": an animation needs at least one frame");
    void* gif = std::exchange(mImpl->gif, nullptr); // closed (and freed) by the plugin either way
    check(codec().gifClose(gif), mPath, "finishing the animation failed");
    replaceFile(mTemp, mPath);
    mDone = true;
}

Image Image::read(const std::string& path)
{
    const image_codec::FileInfo info = fileInfo(path);
    const int nc = info.channels;
    std::vector<float> buf(size_t(info.width) * info.height * nc);
    check(codec().read(path, nc, buf.data()), path, "cannot read image");
    Image img(info.width, info.height);
    for (size_t i = 0; i < img.mPixels.size(); ++i) {
        Vec4 p(0.0f, 0.0f, 0.0f, 1.0f);
        for (int c = 0; c < std::min(nc, 4); ++c) p[c] = buf[i * nc + c];
        if (nc < 3) p = Vec4(p.x, p.x, p.x, nc == 2 ? p.y : 1.0f);
        if (info.srgb)
            for (int c = 0; c < 3; ++c) p[c] = srgbToLinear(p[c]);
        img.mPixels[i] = p;
    }
    return img;
}

} // namespace vdbvox
