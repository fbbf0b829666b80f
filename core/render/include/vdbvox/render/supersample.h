// supersample.h — anti-aliasing shared by every renderer (CPU, CUDA, the
// Embree baseline): RenderSettings::samplesPerPixel = k^2 samples per pixel
// at the centres of a k x k grid of equal sub-pixel strata.  Runs on: host.
//
// A pixel's k^2 samples are exactly the pixel centres of the same camera at k
// times the resolution, so a supersampled frame is that larger frame
// box-filtered down.  Why this and not jittered samples inside each renderer:
// the samples are deterministic (images reproducible, and bit-identical
// across backends and devices, which the parity tests rely on); every
// renderer's per-pixel machinery — the start-depth map, tile culling, Embree
// packets, CUDA blocks — works unchanged on the larger frame; and the voxel
// renders and the polygon baseline take the very same samples, so `compare`
// compares like with like.  The price is memory: the larger frame lives
// whole (16 bytes per sample: 1080p at 16 spp is 530 MB), hence the cap.
// Colours are premultiplied by alpha (as every kernel writes them), so the
// plain mean blends edges with the background correctly.
#pragma once

#include "vdbvox/render/render_settings.h"

namespace vdbvox {

constexpr int kMaxSamplesPerPixel = 64;

/// k for `samplesPerPixel` (1, 4, 9, ..., 64); throws vdbvox::Error naming the
/// accepted values otherwise.
int supersampleFactor(int samplesPerPixel);

/// The settings of the frame k times larger: the same camera and view, one sample per pixel.
RenderSettings supersampledSettings(const RenderSettings& settings, int k);

/// `large` (rendered with supersampledSettings(.., k)) box-filtered down to
/// 1/k of its size: colours and step counts averaged per pixel; rays, total
/// steps and the maximum kept; renderMilliseconds includes the filtering.
RenderResult downsample(RenderResult&& large, int k);

/// Renders `settings` through render(const RenderSettings&), supersampled
/// when settings.samplesPerPixel > 1.
template <class Render>
RenderResult renderWithSamples(const RenderSettings& settings, Render&& render)
{
    const int k = supersampleFactor(settings.samplesPerPixel);
    if (k == 1) return render(settings);
    return downsample(render(supersampledSettings(settings, k)), k);
}

} // namespace vdbvox
