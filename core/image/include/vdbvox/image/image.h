// image.h — a linear float RGBA image and its file I/O through OpenImageIO.
//
// Runs on: host.  Not thread-safe for concurrent writes to the same pixel;
// distinct pixels may be written from different threads.
// Files: the format follows the extension (.png .exr .tif/.tiff .jpg/.jpeg and
// anything else OpenImageIO writes).  8-bit formats are sRGB-encoded; float
// formats (EXR, float TIFF) keep linear values.  Writes go to a temporary file
// in the same folder that is renamed on success.
#pragma once

#include "vdbvox/base/math.h"

#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

class Image {
public:
    Image() = default;
    Image(int width, int height, const Vec4& fill = Vec4(0.0f));

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    const Vec4& at(int x, int y) const { return mPixels[size_t(y) * size_t(mWidth) + size_t(x)]; }
    Vec4& at(int x, int y) { return mPixels[size_t(y) * size_t(mWidth) + size_t(x)]; }
    const std::vector<Vec4>& pixels() const { return mPixels; }
    std::vector<Vec4>& pixels() { return mPixels; }

    /// Writes the image; the file type follows the extension.  Throws vdbvox::Error.
    void write(const std::string& path) const;
    /// Throws vdbvox::Error unless `path` has an extension OpenImageIO can write
    /// and its folder exists (checked before long work starts).
    static void checkWritablePath(const std::string& path);
    /// Reads any image OpenImageIO can open; 8-bit sRGB data is linearised.
    static Image read(const std::string& path);
    /// Width and height of an image file without reading its pixels.
    static void dimensions(const std::string& path, int& width, int& height);
    /// Frames (subimages) in an image file: 1 for still images, N for an animated GIF.
    static int frameCount(const std::string& path);

private:
    int mWidth = 0;
    int mHeight = 0;
    std::vector<Vec4> mPixels;
};

/// An animated GIF written frame by frame through OpenImageIO, so frames need
/// not be kept in memory.  Frames go to a temporary file in the destination's
/// folder, renamed by finish(); a writer destroyed before finish() (an error,
/// an interrupt) removes it, leaving any existing file untouched.
class AnimatedGifWriter {
public:
    AnimatedGifWriter(const std::string& path, int width, int height, int framesPerSecond);
    ~AnimatedGifWriter();
    AnimatedGifWriter(const AnimatedGifWriter&) = delete;
    AnimatedGifWriter& operator=(const AnimatedGifWriter&) = delete;

    /// Appends a frame (same size as the writer's); sRGB-encoded, alpha over black.
    void add(const Image& frame);
    void finish();
    int frameCount() const { return mFrames; }

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    std::string mPath, mTemp;
    int mWidth, mHeight, mFrames = 0;
    bool mDone = false;
};

/// sRGB transfer functions (IEC 61966-2-1).
float linearToSrgb(float linear);
float srgbToLinear(float encoded);

} // namespace vdbvox
