// test_coord.cpp — integer coordinates and inclusive boxes.
#include "vdbvox/base/coord.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/base/voxel.h"

#include <gtest/gtest.h>

using namespace vdbvox;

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
