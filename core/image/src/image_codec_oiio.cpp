// image_codec_oiio.cpp — the image-file plugin (libvdbvox_image_io.so): the
// image_codec.h calls carried out with OpenImageIO.
//
// Runs on: host, loaded on demand by image_io.cpp.  Knows nothing of vdbvox
// beyond image_codec.h; never throws across the boundary (every OpenImageIO
// call's failure comes back as text).
#include "image_codec.h"

#include <OpenImageIO/imageio.h>

#include <exception>
#include <memory>

namespace {

namespace OIIO = OIIO_NAMESPACE;
using vdbvox::image_codec::FileInfo;
using vdbvox::image_codec::Pixels;

std::string lastError(const std::string& fallback)
{
    const std::string e = OIIO::geterror();
    return e.empty() ? fallback : e;
}

std::string canWrite(const std::string& path)
{
    try {
        return OIIO::ImageOutput::create(path) ? "" : "no OpenImageIO writer for this file type";
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string write(const std::string& path, const std::string& temp, const Pixels& px)
{
    try {
        auto out = OIIO::ImageOutput::create(path); // the plugin chosen by the real name
        if (!out) return lastError("no OpenImageIO writer for this file type");
        const OIIO::TypeDesc type = px.isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
        OIIO::ImageSpec spec(px.width, px.height, px.channels, type);
        if (px.channels == 4) spec.alpha_channel = 3;
        spec.attribute("oiio:ColorSpace", px.isFloat ? "Linear" : "sRGB");
        spec.attribute("Software", "vdbvox");
        bool ok = out->open(temp, spec) && out->write_image(type, px.data);
        std::string err = out->geterror();
        ok = out->close() && ok;
        if (ok) return "";
        if (err.empty()) err = out->geterror();
        return err.empty() ? "the writer failed" : err;
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string info(const std::string& path, FileInfo* result)
{
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) return lastError("not an image OpenImageIO can read");
        const OIIO::ImageSpec& spec = in->spec();
        result->width = spec.width;
        result->height = spec.height;
        result->channels = spec.nchannels;
        result->srgb =
            spec.format.basetype == OIIO::TypeDesc::UINT8 || spec.get_string_attribute("oiio:ColorSpace") == "sRGB";
        int frames = 1;
        while (in->seek_subimage(frames, 0)) ++frames;
        result->frames = frames;
        in->close();
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string read(const std::string& path, int channels, float* out)
{
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) return lastError("not an image OpenImageIO can read");
        if (in->spec().nchannels != channels) return "the file changed while it was read";
        if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out)) return in->geterror();
        in->close();
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

struct Gif {
    std::unique_ptr<OIIO::ImageOutput> out;
    OIIO::ImageSpec spec;
    std::string temp;
    int frames = 0;
};

std::string gifOpen(const std::string& path, const std::string& temp, int width, int height, int fps, void** handle)
{
    try {
        auto gif = std::make_unique<Gif>();
        gif->out = OIIO::ImageOutput::create(path);
        if (!gif->out || !gif->out->supports("multiimage"))
            return "this OpenImageIO cannot write animated GIFs (" + lastError("no multi-image GIF writer") + ")";
        gif->spec = OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8);
        const int rate[2] = {fps, 1};
        gif->spec.attribute("FramesPerSecond", OIIO::TypeRational, rate);
        gif->spec.attribute("oiio:ColorSpace", "sRGB");
        gif->spec.attribute("oiio:LoopCount", 0); // loop forever
        gif->temp = temp;
        *handle = gif.release();
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string gifAppend(void* handle, const uint8_t* rgb)
{
    auto* gif = static_cast<Gif*>(handle);
    try {
        // GIF is a multi-image format: the first frame opens the file, each
        // later one appends a subimage.
        const bool opened = gif->frames == 0 ? gif->out->open(gif->temp, gif->spec)
                                             : gif->out->open(gif->temp, gif->spec, OIIO::ImageOutput::AppendSubimage);
        if (!opened || !gif->out->write_image(OIIO::TypeDesc::UINT8, rgb)) return gif->out->geterror();
        ++gif->frames;
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string gifClose(void* handle)
{
    std::unique_ptr<Gif> gif(static_cast<Gif*>(handle));
    try {
        return gif->out->close() ? "" : gif->out->geterror();
    } catch (const std::exception& e) {
        return e.what();
    }
}

void gifDiscard(void* handle)
{
    std::unique_ptr<Gif> gif(static_cast<Gif*>(handle));
    try {
        if (gif->frames > 0) gif->out->close();
    } catch (...) { // discarding after an error: nothing more to report
    }
}

const vdbvox::image_codec::Api kApi = {
    vdbvox::image_codec::kVersion, canWrite, write, info, read, gifOpen, gifAppend, gifClose, gifDiscard};

} // namespace

extern "C" __attribute__((visibility("default"))) const vdbvox::image_codec::Api* vdbvox_image_codec()
{
    return &kApi;
}
