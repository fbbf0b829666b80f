// test_transform.cpp — the index/world map.
#include "vdbvox/base/coord.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/base/voxel.h"

#include <gtest/gtest.h>

using namespace vdbvox;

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
