// test_cuda_render.cpp — CUDA renderer against the CPU renderer (label gpu).
// Every test skips itself when no CUDA device is present.
//
// The binary links the render concern and the CUDA renderer only (no backend:
// tests/architecture checks it), so its scenes are dense views over arrays
// filled here from analytic shapes.
#include "vdbvox/cuda/cuda_renderer.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/views/dense_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

using namespace vdbvox;

namespace {

class CudaRender : public ::testing::Test {
protected:
    void SetUp() override
    {
        std::string reason;
        if (!CudaRenderer::deviceAvailable(&reason)) GTEST_SKIP() << reason;
    }
};

/// A res^3 grid over the world cube [-1, 1]^3: every voxel whose centre is
/// inside `inside` holds `colour`.
struct DenseScene {
    Transform xform;
    std::vector<uint32_t> voxels;
    DenseView view;

    DenseScene(int res, const std::function<bool(const DVec3&)>& inside, Rgba8 colour)
        : xform(2.0 / res, DVec3(-1.0)), voxels(size_t(res) * size_t(res) * size_t(res), 0u)
    {
        view.nx = view.ny = view.nz = res;
        for (int z = 0; z < res; ++z)
            for (int y = 0; y < res; ++y)
                for (int x = 0; x < res; ++x)
                    if (inside(xform.voxelCenter(Coord(x, y, z)))) {
                        voxels[(size_t(z) * res + y) * res + x] = colour.packed();
                        view.activeBounds.expand(Coord(x, y, z));
                    }
        view.data = voxels.data();
    }
    WorldBox worldBounds() const { return xform.worldBox(view.activeBounds); }
};

RenderSettings settingsFor(const DenseScene& scene, RenderMode mode, bool shadows)
{
    RenderSettings s;
    s.camera = autoFrameCamera(scene.worldBounds(), 160, 90, 45.0);
    s.lights = {autoLight(scene.worldBounds(), s.camera)};
    s.mode = mode;
    s.shadows = shadows;
    s.threads = 2;
    return s;
}

bool insideTorus(const DVec3& p) // major radius 0.6, minor 0.25, around the y axis
{
    const double q = std::sqrt(p.x * p.x + p.z * p.z) - 0.6;
    return q * q + p.y * p.y <= 0.25 * 0.25;
}

} // namespace

// First hit: the same voxel and face on both devices; shading may differ by
// float contraction (FMA) on the GPU, so allow 2e-3 per channel (half an 8-bit step).
TEST_F(CudaRender, FirstHitMatchesCpu)
{
    const DenseScene scene(96, insideTorus, Rgba8(230, 140, 60, 255));
    ASSERT_FALSE(scene.view.activeBounds.empty());
    for (bool shadows : {false, true}) {
        const RenderSettings s = settingsFor(scene, RenderMode::First, shadows);
        const RenderResult cpu = CpuRenderer().render(scene.view, scene.xform, s);
        const RenderResult gpu = CudaRenderer().render(scene.view, scene.xform, s);
        size_t coverageMismatch = 0;
        for (size_t i = 0; i < cpu.image.pixels().size(); ++i) {
            const Vec4 a = cpu.image.pixels()[i], b = gpu.image.pixels()[i];
            if (a.w != b.w) {
                ++coverageMismatch;
                continue;
            }
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 2e-3f) << "pixel " << i;
        }
        // Rays grazing a voxel edge may round to the neighbour: at most 0.1% of pixels.
        EXPECT_LE(coverageMismatch, cpu.image.pixels().size() / 1000);
        EXPECT_GT(gpu.deviceBytes, 96u * 96u * 96u * 4u);
    }
}

TEST_F(CudaRender, AccumulateMatchesCpuWithinTolerance)
{
    const DenseScene scene(
        64, [](const DVec3& p) { return glm::length(p) <= 0.8; }, Rgba8(90, 160, 250, 40));
    const RenderSettings s = settingsFor(scene, RenderMode::Accumulate, false);
    const RenderResult cpu = CpuRenderer().render(scene.view, scene.xform, s);
    const RenderResult gpu = CudaRenderer().render(scene.view, scene.xform, s);
    double maxDiff = 0.0;
    for (size_t i = 0; i < cpu.image.pixels().size(); ++i)
        for (int c = 0; c < 4; ++c)
            maxDiff = std::max(maxDiff, double(std::abs(cpu.image.pixels()[i][c] - gpu.image.pixels()[i][c])));
    EXPECT_LT(maxDiff, 1e-2);
}
