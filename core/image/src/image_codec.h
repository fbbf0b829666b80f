// image_codec.h — the boundary between vdbvox and its image-file plugin,
// libvdbvox_image_io.so: the only code that links OpenImageIO.
//
// Runs on: host.  OpenImageIO pulls in about 260 shared libraries, whose
// loading and symbol binding took 0.2 s at every process start; behind this
// boundary they load only when a command reads or writes an image file
// (image_io.cpp dlopens the plugin on first use).  Plain data crosses it —
// sizes, pixel buffers, paths, and errors as text — so the plugin needs
// nothing of vdbvox and no exception crosses the shared-object boundary.
#pragma once

#include <cstdint>
#include <string>

namespace vdbvox::image_codec {

constexpr int kVersion = 1;

/// Interleaved pixels, row 0 first: `channels` per pixel, float or 8-bit.
struct Pixels {
    int width = 0, height = 0, channels = 0;
    bool isFloat = false; ///< float: linear values; 8-bit: sRGB-encoded
    const void* data = nullptr;
};

/// What an image file holds, without its pixels.
struct FileInfo {
    int width = 0, height = 0, channels = 0;
    int frames = 1;    ///< subimages (an animated GIF's frames)
    bool srgb = false; ///< 8-bit data or tagged sRGB: linearise on reading
};

/// Each call returns "" on success, else the sentence to report (without the
/// file name, which the caller adds).
struct Api {
    int version;
    /// Whether OpenImageIO has a writer for `path`'s extension.
    std::string (*canWrite)(const std::string& path);
    /// Writes `pixels` to `temp`, in the format `path`'s extension names.
    std::string (*write)(const std::string& path, const std::string& temp, const Pixels& pixels);
    std::string (*info)(const std::string& path, FileInfo* info);
    /// Reads the first subimage as `channels` floats per pixel into `out`.
    std::string (*read)(const std::string& path, int channels, float* out);
    /// Animated GIF: open (writes go to `temp`), append 8-bit RGB frames, close.
    std::string (*gifOpen)(const std::string& path, const std::string& temp, int width, int height, int framesPerSecond,
                           void** handle);
    std::string (*gifAppend)(void* handle, const uint8_t* rgb);
    /// Finishes the file and frees the handle.
    std::string (*gifClose)(void* handle);
    /// Frees the handle without finishing (after an error or an interrupt).
    void (*gifDiscard)(void* handle);
};

} // namespace vdbvox::image_codec

/// The plugin's one exported symbol.
extern "C" const vdbvox::image_codec::Api* vdbvox_image_codec();
