// test_voxel.cpp — the packed RGBA8 voxel.
#include "vdbvox/base/coord.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/base/voxel.h"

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
