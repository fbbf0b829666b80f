// viewer/jpeg_encoder.h — 8-bit RGB frames to JPEG for the viewer
// (libjpeg-turbo's TurboJPEG API).  Runs on: host.
//
// JPEG rather than PNG for frames: a 1920x1080 frame of a shaded model is
// ~100-200 KB at quality 85 against ~1-2 MB of PNG, and TurboJPEG encodes it
// in a few milliseconds on one core, where zlib at any useful level takes
// tens.  Screenshots are PNG (lossless, from the image writer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vdbvox::cli {

/// `rgb`: width x height x 3 bytes, rows top first.  quality 1..100.
std::string encodeJpeg(const std::vector<uint8_t>& rgb, int width, int height, int quality);

/// Decodes a JPEG to RGB (for tests): false when it is not one.
bool decodeJpeg(const std::string& jpeg, std::vector<uint8_t>& rgb, int& width, int& height);

} // namespace vdbvox::cli
