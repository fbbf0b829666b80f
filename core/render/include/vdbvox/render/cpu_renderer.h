// render/cpu_renderer.h — the CPU reference renderer: the shared kernel body
// over image tiles scheduled by TBB.
//
// Runs on: host.  render() is const and may be called from several threads at
// once; each call uses its own TBB arena of settings.threads workers.  It
// takes a view and its transform — a Volume gives both (view(), transform())
// — so the renderer depends on the views, never on a backend.
#pragma once

#include "vdbvox/render/render_settings.h"
#include "vdbvox/views/volume_view.h"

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

} // namespace vdbvox
