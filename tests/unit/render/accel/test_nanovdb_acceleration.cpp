// test_nanovdb_acceleration.cpp — the NanoVDB view's per-frame cube table:
// its brick DDA over the leaves gives the plain walk's first spans, and the
// frame renders the same image with fewer steps.
#include "render_lanes.h"
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"
#include "unit/render/render_fixtures.h"

#include "vdbvox/base/system.h"
#include "vdbvox/render/accel/frame_acceleration.h"
#include "vdbvox/render/accel/nanovdb_acceleration.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/views/nanovdb_view.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/volume/registry.h"

#include <gtest/gtest.h>

using namespace vdbvox;
using vdbvox::test::mixedOctree;
using vdbvox::test::testRays;

// Scattered voxels (leaves), a solid block (leaves and, where OpenVDB prunes
// it, tiles) and a translucent shell, walked by rays chosen to tie at cube
// edges and corners: the same voxel, value, entry time and entered face as
// the view's plain walk, and the same shadow answers.
TEST(NanoVdbBrickGrid, FirstSpansAreThePlainWalksBitForBit)
{
    constexpr int res = 96;
    const auto octree = mixedOctree(res);
    const auto vdb = convertVolume(*octree, BackendRegistry::global().require("vdb"));
    const NanoVdbView plain = std::get<NanoVdbView>(vdb->view());
    NanoVdbView fast = plain;
    const auto content = ViewAcceleration<NanoVdbView>::build(fast);
    ViewAcceleration<NanoVdbView>::attach(fast, content);
    ASSERT_TRUE(fast.cubes.enabled());
    ASSERT_FALSE(plain.cubes.enabled());
    EXPECT_GT(content.bytes(), 0u);
    size_t hits = 0;
    for (const Ray& ray : testRays(res, 40000)) {
        detail::FirstHitVisitor a, b;
        plain.march(ray, a);
        fast.march(ray, b);
        ASSERT_EQ(a.hit, b.hit) << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z;
        detail::OcclusionVisitor oa, ob;
        plain.march(ray, oa);
        fast.march(ray, ob);
        ASSERT_EQ(oa.occluded, ob.occluded);
        if (!a.hit) continue;
        ++hits;
        ASSERT_EQ(a.span.voxel, b.span.voxel);
        ASSERT_EQ(a.span.value, b.span.value);
        ASSERT_EQ(a.span.t0, b.span.t0);
        ASSERT_EQ(a.span.enteredAxis, b.span.enteredAxis);
    }
    EXPECT_GT(hits, 4000u);
    // The renderer's SIMD lanes walk the leaves as the scalar walk does (no
    // bit masks here: the lanes read each leaf's values, as occupied() does).
    const std::vector<Ray> rays = testRays(res, 20000);
    const std::vector<FirstHitRecord> scalar = walkFirstHits(fast, rays, RaySimd::Off);
    for (RaySimd simd : test::laneCopiesOfThisCpu()) {
        const std::vector<FirstHitRecord> packed = walkFirstHits(fast, rays, simd);
        for (size_t i = 0; i < rays.size(); ++i) {
            ASSERT_EQ(packed[i].hit, scalar[i].hit) << raySimdName(simd) << " ray " << i;
            ASSERT_EQ(packed[i].steps, scalar[i].steps) << raySimdName(simd) << " ray " << i;
            if (!scalar[i].hit) continue;
            ASSERT_EQ(packed[i].span.voxel, scalar[i].span.voxel) << raySimdName(simd) << " ray " << i;
            ASSERT_EQ(packed[i].span.t0, scalar[i].span.t0) << raySimdName(simd) << " ray " << i;
            ASSERT_EQ(packed[i].span.enteredAxis, scalar[i].span.enteredAxis) << raySimdName(simd) << " ray " << i;
        }
    }
    // A device copy never carries the host table.
    EXPECT_FALSE(fast.withBuffer(fast.buffer()).cubes.enabled());
}

// The start-depth map's refinement from the leaves: NanoVDB's masks (word
// x, bit 8y + z) handed out in the refinement's layout (word z, bit x +
// 8y), exactly the active voxels; a tile is whole, an absent cube empty.
TEST(NanoVdbLeafRefinement, AnswersAreTheVoxels)
{
    const auto octree = mixedOctree(96);
    const auto vdb = convertVolume(*octree, BackendRegistry::global().require("vdb"));
    NanoVdbView view = std::get<NanoVdbView>(vdb->view());
    const auto content = ViewAcceleration<NanoVdbView>::build(view);
    ViewAcceleration<NanoVdbView>::attach(view, content);
    ASSERT_TRUE(view.cubes.enabled());
    const NanoVdbLeafRefinement refinement(view);
    EXPECT_GT(test::expectRefinementIsTheVoxels(refinement, view.cubes.origin, view.cubes.dims, *octree), 300u);
}

// Through the renderer: the accelerated frame (cube table, leaf-refined
// start depths) is the frame without acceleration bit for bit.  (Steps are
// not compared: the brick walk counts voxels and cubes, the plain walk nodes.)
TEST(NanoVdbBrickGrid, AcceleratedFramesAreThePlainFrames)
{
    const auto octree = mixedOctree(96);
    const auto vdb = convertVolume(*octree, BackendRegistry::global().require("vdb"));
    RenderSettings s = test::lookAtSettings(160, 120, 50.0, DVec3(1.6, 1.2, 2.4), DVec3(0, 0, 0));
    s.threads = 2;
    s.shadows = true;
    s.lights = {autoLight(vdb->worldBounds(), s.camera)};
    const RenderResult fast = CpuRenderer().render(vdb->view(), vdb->transform(), s);
    RenderSettings off = s;
    off.acceleration = false;
    const RenderResult plain = CpuRenderer().render(vdb->view(), vdb->transform(), off);
    EXPECT_EQ(test::countDifferentPixels(fast.image, plain.image), 0u);
    EXPECT_GT(fast.brickBytes, 0u) << "the frame built the cube table";
    EXPECT_EQ(plain.brickBytes, 0u);
}
