// embree_renderer.h — the polygon baseline: the source mesh ray-traced with
// Embree 3 under the same camera, lights, shadow rays and Lambert shading as
// the voxel renderers, so every voxel image has its polygon counterpart.
//
// Runs on: host.  render() is const and thread-compatible; the Embree scene is
// built once per EmbreeRenderer (construction) and reused across frames.
// Embree headers stay in embree_renderer.cpp.
#pragma once

#include "vdbvox/mesh/mesh.h"
#include "vdbvox/render/render_settings.h"

#include <memory>

namespace vdbvox {

/// Which Embree ray API renders the baseline (bench_grid times both).
enum class EmbreeApi { Single, Packet16 };
const char* embreeApiName(EmbreeApi api);

class EmbreeRenderer {
public:
    /// Builds the Embree scene (BVH) for `mesh`; throws vdbvox::Error on failure.
    explicit EmbreeRenderer(const Mesh& mesh);
    ~EmbreeRenderer();
    EmbreeRenderer(const EmbreeRenderer&) = delete;
    EmbreeRenderer& operator=(const EmbreeRenderer&) = delete;

    /// First-hit rendering with face normals (the mode setting must be First),
    /// through Embree's single-ray API (rtcIntersect1/rtcOccluded1) or its
    /// 16-wide packets with the coherent flag (4x4 pixels; rtcOccluded16 per
    /// light); the image is the same, the statistics' device names the API.
    RenderResult render(const RenderSettings& settings, EmbreeApi api = EmbreeApi::Packet16) const;
    /// Milliseconds the BVH build took.
    double buildMilliseconds() const;

    struct Impl;

private:
    std::unique_ptr<Impl> mImpl;
};

} // namespace vdbvox
