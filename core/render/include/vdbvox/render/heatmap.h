// heatmap.h — the per-pixel traversal cost as an image (the thesis's Fig. 26).
//
// Runs on: host.  A pure function of a render's step counts.
#pragma once

#include "vdbvox/image/image.h"
#include "vdbvox/render/render_settings.h"

#include <cstdint>

namespace vdbvox {

/// Traversal steps mapped through a black-blue-magenta-orange-yellow-white
/// scale, 0 steps black and `maxSteps` white (0: the frame's own maximum).
/// Needs a result rendered with RenderSettings::keepStepImage; throws
/// vdbvox::Error otherwise.
Image stepHeatmap(const RenderResult& result, uint32_t maxSteps = 0);

} // namespace vdbvox
