// render/cpu_renderer.h — the CPU reference renderer: the shared kernel body
// over image tiles scheduled by TBB.
//
// Runs on: host.  render() is const and may be called from several threads at
// once; each call uses its own TBB arena of settings.threads workers.  It
// takes a view and its transform — a Volume gives both (view(), transform())
// — so the renderer depends on the views, never on a backend.
#pragma once

#include "vdbvox/base/ray.h"
#include "vdbvox/render/render_settings.h"
#include "vdbvox/views/span.h"
#include "vdbvox/views/volume_view.h"

#include <vector>

namespace vdbvox {

class Transform;

class CpuRenderer {
public:
    /// Renders `view` (e.g. Volume::view(), or an octree view at a level of
    /// detail), whose index space `xform` maps to the world.  Unless
    /// settings.acceleration is off, the frame's acceleration is built first
    /// (render/accel/frame_acceleration.h); the image is the same either way.
    /// Throws vdbvox::Error on bad settings.
    RenderResult render(const VolumeView& view, const Transform& xform, const RenderSettings& settings) const;
};

/// One ray's first span and the steps its walk took.
struct FirstHitRecord {
    bool hit = false;
    Span span;
    uint32_t steps = 0;
};

/// The first spans of `rays` through `view`, walked as the CPU renderer
/// walks first-hit rays with `simd`: Off, by view.march() one ray at a time;
/// Sse4 or Avx2, in that instruction set's SIMD lanes (which need a view
/// whose first-span walks take the brick DDA: an octree, DAG or NanoVDB view
/// with its cube table attached).  For parity tests on rays no camera makes
/// on purpose (exact ties at cube edges and corners); throws vdbvox::Error
/// where the lanes cannot walk the view or the CPU lacks the instruction set.
std::vector<FirstHitRecord> walkFirstHits(const VolumeView& view, const std::vector<Ray>& rays, RaySimd simd);

} // namespace vdbvox
