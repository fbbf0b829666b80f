// render_fixtures.h — scenes and settings shared by the renderer tests
// (test-only, host).
#pragma once

#include "vdbvox/image/image.h"
#include "vdbvox/render/render_settings.h"
#include "vdbvox/volume/dense_volume.h"

#include <cstddef>

namespace vdbvox::test {

/// An empty dense res^3 grid over the world cube [-1, 1]^3.
inline DenseVolume denseGrid(int res)
{
    return DenseVolume(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
}

/// A w x h frame from `eye` towards `target`, 2 threads, transparent background.
inline RenderSettings lookAtSettings(int w, int h, double fov, const DVec3& eye, const DVec3& target)
{
    RenderSettings s;
    s.camera = Camera(w, h, fov);
    s.camera.lookAt(eye, target);
    s.threads = 2;
    s.background = Vec4(0.0f);
    return s;
}

/// Pixels more than half opaque.
inline size_t coveredPixels(const Image& img)
{
    size_t n = 0;
    for (const Vec4& p : img.pixels()) n += p.w > 0.5f ? 1 : 0;
    return n;
}

} // namespace vdbvox::test
