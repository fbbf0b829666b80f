// cuda/cuda_renderer.h — the CUDA renderer: the shared kernel body, one thread per pixel.
//
// Runs on: host API; the work runs on the GPU.  This header includes no CUDA
// headers, so code that uses the renderer compiles with the plain C++ compiler.
// Not thread-safe: use one CudaRenderer per host thread.  Like the CPU
// renderer it takes a view and its transform (a Volume gives both: view(),
// transform()), so this module depends on the render and views concerns only
// and on no backend's host library.
#pragma once

#include "vdbvox/render/render_settings.h"
#include "vdbvox/views/volume_view.h"

#include <string>

namespace vdbvox {

class Transform;

class CudaRenderer {
public:
    /// True when a CUDA device can be used; otherwise `reason` says why in one sentence.
    static bool deviceAvailable(std::string* reason = nullptr);
    /// Name of device 0, e.g. "NVIDIA H100 80GB HBM3" ("" without a device).
    static std::string deviceName();

    /// Uploads the view's buffer, renders one warm-up frame and one timed frame
    /// (CUDA events), downloads the image; `xform` maps the view's index
    /// space to the world.  Throws vdbvox::Error on any CUDA failure (with
    /// file and line) or when no device is present.
    RenderResult render(const VolumeView& view, const Transform& xform, const RenderSettings& settings) const;
};

} // namespace vdbvox
