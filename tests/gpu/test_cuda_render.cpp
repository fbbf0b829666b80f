// test_cuda_render.cpp — CUDA renderer against the CPU renderer (label gpu).
// Every test skips itself when no CUDA device is present.
#include "vdbvox/cpu_renderer.h"
#include "vdbvox/cuda_renderer.h"
#include "vdbvox/dense_volume.h"
#include "vdbvox/procedural.h"

#include <gtest/gtest.h>

#include <cmath>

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

RenderSettings scene(const Volume& v, RenderMode mode, bool shadows)
{
    RenderSettings s;
    s.camera = autoFrameCamera(v, 160, 90, 45.0);
    s.lights = {autoLight(v, s.camera)};
    s.mode = mode;
    s.shadows = shadows;
    s.threads = 2;
    return s;
}

} // namespace

// First hit: the same voxel and face on both devices; shading may differ by
// float contraction (FMA) on the GPU, so allow 2e-3 per channel (half an 8-bit step).
TEST_F(CudaRender, FirstHitMatchesCpu)
{
    DenseVolume vol(CoordBBox::fromDim(96, 96, 96), Transform(2.0 / 96, DVec3(-1.0)));
    generateInto(vol, *makeShape("torus", {}), Rgba8(230, 140, 60, 255));
    for (bool shadows : {false, true}) {
        const RenderSettings s = scene(vol, RenderMode::First, shadows);
        const RenderResult cpu = CpuRenderer().render(vol, s);
        const RenderResult gpu = CudaRenderer().render(vol, s);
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
    DenseVolume vol(CoordBBox::fromDim(64, 64, 64), Transform(2.0 / 64, DVec3(-1.0)));
    generateInto(vol, *makeShape("sphere", {}), Rgba8(90, 160, 250, 40));
    const RenderSettings s = scene(vol, RenderMode::Accumulate, false);
    const RenderResult cpu = CpuRenderer().render(vol, s);
    const RenderResult gpu = CudaRenderer().render(vol, s);
    double maxDiff = 0.0;
    for (size_t i = 0; i < cpu.image.pixels().size(); ++i)
        for (int c = 0; c < 4; ++c)
            maxDiff = std::max(maxDiff, double(std::abs(cpu.image.pixels()[i][c] - gpu.image.pixels()[i][c])));
    EXPECT_LT(maxDiff, 1e-2);
}
