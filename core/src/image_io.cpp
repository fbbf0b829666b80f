// image_io.cpp — Image file I/O through OpenImageIO (host): the format follows
// the extension; 8-bit formats are sRGB-encoded; writes are atomic.
#include "vdbvox/binary_io.h"
#include "vdbvox/error.h"
#include "vdbvox/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>

namespace vdbvox {

namespace OIIO = OIIO_NAMESPACE;

namespace {

bool isFloatFormat(const std::string& ext) { return ext == ".exr" || ext == ".hdr"; }
bool hasNoAlpha(const std::string& ext) { return ext == ".jpg" || ext == ".jpeg"; }

} // namespace

void Image::checkWritablePath(const std::string& path)
{
    const std::string ext = lowerExtension(path);
    VDBVOX_CHECK(!ext.empty(), path, ": no file extension to choose an image format from "
                                     "(use .png, .exr, .tif or .jpg)");
    checkWritable(path);
    auto out = OIIO::ImageOutput::create(path);
    VDBVOX_CHECK(out, path, ": OpenImageIO cannot write '", ext, "' files (use .png, .exr, .tif or .jpg)");
}

void Image::write(const std::string& path) const
{
    VDBVOX_CHECK(mWidth > 0 && mHeight > 0, path, ": cannot write an empty image");
    const std::string ext = lowerExtension(path);
    VDBVOX_CHECK(!ext.empty(), path, ": no file extension to choose an image format from "
                                     "(use .png, .exr, .tif or .jpg)");
    checkWritable(path);
    const std::string temp = temporarySiblingPath(path);
    auto out = OIIO::ImageOutput::create(path); // choose the plugin by the real name
    VDBVOX_CHECK(out, path, ": OpenImageIO cannot write '", ext, "' files (", OIIO::geterror(), ")");

    const int channels = hasNoAlpha(ext) ? 3 : 4;
    const bool asFloat = isFloatFormat(ext);
    OIIO::ImageSpec spec(mWidth, mHeight, channels, asFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    if (channels == 4) spec.alpha_channel = 3;
    spec.attribute("oiio:ColorSpace", asFloat ? "Linear" : "sRGB");
    spec.attribute("Software", "vdbvox");

    bool ok = false;
    if (asFloat) {
        std::vector<float> buf(size_t(mWidth) * mHeight * channels);
        for (size_t i = 0; i < mPixels.size(); ++i)
            for (int c = 0; c < channels; ++c) buf[i * channels + c] = mPixels[i][c];
        ok = out->open(temp, spec) && out->write_image(OIIO::TypeDesc::FLOAT, buf.data());
    } else {
        std::vector<uint8_t> buf(size_t(mWidth) * mHeight * channels);
        for (size_t i = 0; i < mPixels.size(); ++i) {
            for (int c = 0; c < channels; ++c) {
                const float v = c < 3 ? linearToSrgb(mPixels[i][c]) : std::clamp(mPixels[i][c], 0.0f, 1.0f);
                buf[i * channels + c] = uint8_t(std::lround(v * 255.0f));
            }
        }
        ok = out->open(temp, spec) && out->write_image(OIIO::TypeDesc::UINT8, buf.data());
    }
    std::string err = out->geterror();
    ok = out->close() && ok;
    if (!ok) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw Error(path + ": writing the image failed: " + (err.empty() ? out->geterror() : err));
    }
    replaceFile(temp, path);
}

void Image::dimensions(const std::string& path, int& width, int& height)
{
    auto in = OIIO::ImageInput::open(path);
    VDBVOX_CHECK(in, path, ": cannot read image (", OIIO::geterror(), ")");
    width = in->spec().width;
    height = in->spec().height;
    in->close();
    VDBVOX_CHECK(width > 0 && height > 0, path, ": image has no pixels");
}

int Image::frameCount(const std::string& path)
{
    auto in = OIIO::ImageInput::open(path);
    VDBVOX_CHECK(in, path, ": cannot read image (", OIIO::geterror(), ")");
    int n = 1;
    while (in->seek_subimage(n, 0)) ++n;
    in->close();
    return n;
}

struct AnimatedGifWriter::Impl {
    std::unique_ptr<OIIO::ImageOutput> out;
    OIIO::ImageSpec spec;
};

AnimatedGifWriter::AnimatedGifWriter(const std::string& path, int width, int height, int framesPerSecond)
    : mImpl(std::make_unique<Impl>()), mPath(path), mWidth(width), mHeight(height)
{
    VDBVOX_CHECK(lowerExtension(path) == ".gif", path, ": an animation is written as .gif");
    VDBVOX_CHECK(width > 0 && height > 0 && framesPerSecond > 0 && framesPerSecond <= 100, path,
                 ": bad animation size or frame rate");
    checkWritable(path);
    mTemp = temporarySiblingPath(path);
    mImpl->out = OIIO::ImageOutput::create(path);
    VDBVOX_CHECK(mImpl->out && mImpl->out->supports("multiimage"), path,
                 ": this OpenImageIO cannot write animated GIFs (", OIIO::geterror(), ")");
    mImpl->spec = OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8);
    const int rate[2] = {framesPerSecond, 1};
    mImpl->spec.attribute("FramesPerSecond", OIIO::TypeRational, rate);
    mImpl->spec.attribute("oiio:ColorSpace", "sRGB");
    mImpl->spec.attribute("oiio:LoopCount", 0); // loop forever
}

AnimatedGifWriter::~AnimatedGifWriter()
{
    if (mDone) return;
    if (mImpl->out && mFrames > 0) mImpl->out->close();
    std::error_code ec;
    std::filesystem::remove(mTemp, ec);
}

void AnimatedGifWriter::add(const Image& frame)
{
    VDBVOX_CHECK(!mDone, mPath, ": frame added after finish()");
    VDBVOX_CHECK(frame.width() == mWidth && frame.height() == mHeight, mPath, ": frame ", mFrames, " is ", frame.width(),
                 "x", frame.height(), ", the animation ", mWidth, "x", mHeight);
    std::vector<uint8_t> rgb(size_t(mWidth) * mHeight * 3);
    const auto& px = frame.pixels();
    for (size_t i = 0; i < px.size(); ++i)
        for (int c = 0; c < 3; ++c) // premultiplied colour over black
            rgb[i * 3 + c] = uint8_t(std::lround(linearToSrgb(std::clamp(px[i][c], 0.0f, 1.0f)) * 255.0f));
    // GIF is a multi-image format: the first frame opens the file, each later
    // one appends a subimage.
    const bool opened = mFrames == 0 ? mImpl->out->open(mTemp, mImpl->spec)
                                     : mImpl->out->open(mTemp, mImpl->spec, OIIO::ImageOutput::AppendSubimage);
    VDBVOX_CHECK(opened && mImpl->out->write_image(OIIO::TypeDesc::UINT8, rgb.data()), mPath, ": writing frame ", mFrames,
                 " failed: ", mImpl->out->geterror());
    ++mFrames;
}

void AnimatedGifWriter::finish()
{
    VDBVOX_CHECK(mFrames > 0, mPath, ": an animation needs at least one frame");
    const bool ok = mImpl->out->close();
    VDBVOX_CHECK(ok, mPath, ": finishing the animation failed: ", mImpl->out->geterror());
    replaceFile(mTemp, mPath);
    mDone = true;
}

Image Image::read(const std::string& path)
{
    auto in = OIIO::ImageInput::open(path);
    VDBVOX_CHECK(in, path, ": cannot read image (", OIIO::geterror(), ")");
    const OIIO::ImageSpec& spec = in->spec();
    VDBVOX_CHECK(spec.width > 0 && spec.height > 0 && spec.nchannels > 0, path, ": image has no pixels");
    std::vector<float> buf(size_t(spec.width) * spec.height * spec.nchannels);
    VDBVOX_CHECK(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data()), path, ": ", in->geterror());
    const bool srgb = spec.format.basetype == OIIO::TypeDesc::UINT8 ||
                      spec.get_string_attribute("oiio:ColorSpace") == "sRGB";
    Image img(spec.width, spec.height);
    const int nc = spec.nchannels;
    for (size_t i = 0; i < img.mPixels.size(); ++i) {
        Vec4 p(0.0f, 0.0f, 0.0f, 1.0f);
        for (int c = 0; c < std::min(nc, 4); ++c) p[c] = buf[i * nc + c];
        if (nc < 3) p = Vec4(p.x, p.x, p.x, nc == 2 ? p.y : 1.0f);
        if (srgb)
            for (int c = 0; c < 3; ++c) p[c] = srgbToLinear(p[c]);
        img.mPixels[i] = p;
    }
    in->close();
    return img;
}

} // namespace vdbvox
