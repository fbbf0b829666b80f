// test_voxel.cpp — the packed RGBA8 voxel, coordinates and boxes.
#include "vdbvox/coord.h"
#include "vdbvox/transform.h"
#include "vdbvox/voxel.h"

#include <gtest/gtest.h>

using namespace vdbvox;

TEST(Voxel, RedIsMostSignificantAlphaLeast)
{
    const Rgba8 v(0x12, 0x34, 0x56, 0x78);
    EXPECT_EQ(v.packed(), 0x12345678u);
    EXPECT_EQ(v.r(), 0x12);
    EXPECT_EQ(v.g(), 0x34);
    EXPECT_EQ(v.b(), 0x56);
    EXPECT_EQ(v.a(), 0x78);
    EXPECT_EQ(Rgba8(0xff000000u).r(), 255);
    EXPECT_EQ(Rgba8(0x000000ffu).a(), 255);
}

TEST(Voxel, EmptyMeansAlphaZeroAndNormalisesToZero)
{
    const Rgba8 clear(10, 20, 30, 0);
    EXPECT_TRUE(clear.isEmpty());
    EXPECT_EQ(clear.normalized().packed(), 0u);
    const Rgba8 solid(10, 20, 30, 1);
    EXPECT_FALSE(solid.isEmpty());
    EXPECT_EQ(solid.normalized(), solid);
}

TEST(Voxel, FloatConversionRoundsAndClamps)
{
    const Rgba8 v = Rgba8::fromFloat(1.0f, 0.5f, -2.0f, 3.0f);
    EXPECT_EQ(v.r(), 255);
    EXPECT_EQ(v.g(), 128);
    EXPECT_EQ(v.b(), 0);
    EXPECT_EQ(v.a(), 255);
    EXPECT_FLOAT_EQ(Rgba8(0, 0, 0, 51).af(), 0.2f);
}

TEST(CoordBBox, ExpandContainsAndVolume)
{
    CoordBBox b;
    EXPECT_TRUE(b.empty());
    EXPECT_EQ(b.volume(), 0);
    b.expand(Coord(1, 2, 3));
    b.expand(Coord(-1, 5, 3));
    EXPECT_EQ(b.min, Coord(-1, 2, 3));
    EXPECT_EQ(b.max, Coord(1, 5, 3));
    EXPECT_EQ(b.volume(), 3 * 4 * 1);
    EXPECT_TRUE(b.contains(Coord(0, 4, 3)));
    EXPECT_FALSE(b.contains(Coord(0, 4, 4)));
}

TEST(Coord, LexicographicOrderIsXMajor)
{
    EXPECT_TRUE(Coord(0, 9, 9) < Coord(1, 0, 0));
    EXPECT_TRUE(Coord(1, 0, 9) < Coord(1, 1, 0));
    EXPECT_TRUE(Coord(1, 1, 0) < Coord(1, 1, 1));
    EXPECT_FALSE(Coord(1, 1, 1) < Coord(1, 1, 1));
}

TEST(Transform, IndexWorldRoundTripAndVoxelCentre)
{
    const Transform t(0.5, DVec3(-1.0, 2.0, 0.0));
    const DVec3 w = t.voxelCenter(Coord(2, 0, -2));
    EXPECT_DOUBLE_EQ(w.x, -1.0 + 2.5 * 0.5);
    EXPECT_DOUBLE_EQ(w.y, 2.0 + 0.25);
    EXPECT_DOUBLE_EQ(w.z, -0.75);
    const DVec3 i = t.worldToIndex(w);
    EXPECT_DOUBLE_EQ(i.x, 2.5);
    EXPECT_DOUBLE_EQ(i.z, -1.5);
}

TEST(Transform, FittingCoversTheLongestAxis)
{
    const Transform t = Transform::fitting(DVec3(0, 0, 0), DVec3(4, 2, 1), 8);
    EXPECT_DOUBLE_EQ(t.voxelSize(), 0.5);
    EXPECT_DOUBLE_EQ(t.origin().x, 0.0);
    EXPECT_DOUBLE_EQ(t.origin().y, 1.0 - 2.0); // centred: the 4-unit cube around y = 1
}
