// test_nanovdb_grid.cpp — the NanoVDB grid built without OpenVDB holds the
// vdb backend's voxels and renders its images bit for bit.
#include "test_util.h"

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/vdb/nanovdb_grid.h"
#include "vdbvox/vdb/vdb_volume.h"

#include <gtest/gtest.h>

#include <random>

using namespace vdbvox;

TEST(NanoVdbGrid, SameVoxelsAndImagesAsTheVdbBackendsView)
{
    VdbVolume v(CoordBBox::fromDim(80, 80, 80), Transform(2.0 / 80, DVec3(-1.0)));
    generateInto(v, *makeShape("torus", {}), Rgba8(230, 140, 60, 255));
    generateInto(v, *makeShape("sphere", parseShapeParams("radius=0.3")), Rgba8(40, 90, 200, 120));
    std::mt19937 rng(4);
    std::uniform_int_distribution<int> pos(0, 79);
    for (int i = 0; i < 200; ++i) v.setVoxel(Coord(pos(rng), pos(rng), pos(rng)), Rgba8(uint8_t(i), 200, 9, 255));
    const NanoVdbGrid grid = NanoVdbGrid::build(v);
    const NanoVdbView built = grid.view();
    const NanoVdbView converted = std::get<NanoVdbView>(v.view());
    ASSERT_TRUE(built.grid);
    EXPECT_GT(grid.bytes(), 0u);
    EXPECT_EQ(built.bounds(), converted.bounds());
    for (int z = -1; z <= 80; ++z)
        for (int y = -1; y <= 80; ++y)
            for (int x = -1; x <= 80; ++x)
                ASSERT_EQ(built.value(Coord(x, y, z)), converted.value(Coord(x, y, z))) << x << "," << y << "," << z;
    for (const RenderMode mode : {RenderMode::First, RenderMode::Accumulate, RenderMode::Average, RenderMode::Max}) {
        RenderSettings s;
        s.camera = autoFrameCamera(v.worldBounds(), 120, 90, 45.0);
        s.lights = {autoLight(v.worldBounds(), s.camera)};
        s.mode = mode;
        s.shadows = mode == RenderMode::First;
        s.threads = 2;
        const RenderResult a = CpuRenderer().render(built, v.transform(), s);
        const RenderResult b = CpuRenderer().render(converted, v.transform(), s);
        std::string first;
        EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << renderModeName(mode) << ": " << first;
    }
}
