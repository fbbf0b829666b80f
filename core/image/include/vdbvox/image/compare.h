// image/compare.h — how far two images of one view differ, as a viewer sees it.
//
// Runs on: host.  Pure functions.  Differences are taken in the 8-bit values
// an image file would hold: colour sRGB-encoded, alpha linear, both clamped
// to [0, 1] — a float difference no viewer can see does not count.  Used by
// `vdbvox compare` and by the golden-image tests.
#pragma once

#include "vdbvox/image/image.h"

#include <cstdint>

namespace vdbvox {

/// Channel value v (linear, any range) as the 8-bit level a viewer sees:
/// sRGB-encoded when `colour`, linear for alpha.
int encodedLevel(float v, bool colour);

struct ImageDifference {
    double psnr = 0.0;                  ///< over RGB, in dB; +infinity when identical
    double differingFraction = 0.0;     ///< pixels with any channel (alpha too) different
    int largestDifference = 0;          ///< the largest channel difference, in levels
    uint64_t pixelsBeyondTolerance = 0; ///< pixels with a channel more than `tolerance` levels off
    // Renders of one scene (RGB premultiplied by alpha), split as a viewer
    // judges them: the shading where both images cover the pixel, and the
    // silhouette where only one does.
    double shadingPsnr = 0.0;         ///< over RGB where both alphas are non-zero; +infinity when equal there
    double bothCoveredFraction = 0.0; ///< pixels both images cover (alpha level > 0)
    double silhouetteFraction = 0.0;  ///< pixels exactly one image covers
};

/// Compares images of the same size; throws vdbvox::Error otherwise.
ImageDifference compareImages(const Image& a, const Image& b, int tolerance = 0);

} // namespace vdbvox
