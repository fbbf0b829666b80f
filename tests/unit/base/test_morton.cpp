// test_morton.cpp — Morton keys: round trips, bit layout and the octree order.
#include "vdbvox/base/morton.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

using namespace vdbvox;

TEST(Morton, EncodeDecodeRoundTripsEveryBit)
{
    const uint32_t top = (uint32_t(1) << kMortonBitsPerAxis) - 1;
    std::mt19937 rng(1);
    std::uniform_int_distribution<uint32_t> coord(0, top);
    for (int i = 0; i < 20000; ++i) {
        const uint32_t x = i == 0 ? top : coord(rng), y = i == 0 ? 0 : coord(rng), z = i == 0 ? top : coord(rng);
        uint32_t dx = 0, dy = 0, dz = 0;
        mortonDecode(mortonEncode(x, y, z), dx, dy, dz);
        ASSERT_EQ(dx, x);
        ASSERT_EQ(dy, y);
        ASSERT_EQ(dz, z);
    }
    EXPECT_EQ(mortonEncode(top, top, top), (uint64_t(1) << 63) - 1); // 63 bits, all used
}

// Bit 3b is x's bit b, 3b+1 y's, 3b+2 z's: the child index at a level is
// x | y << 1 | z << 2 of that level's bits.
TEST(Morton, BitLayoutIsXThenYThenZ)
{
    EXPECT_EQ(mortonEncode(1, 0, 0), 1u);
    EXPECT_EQ(mortonEncode(0, 1, 0), 2u);
    EXPECT_EQ(mortonEncode(0, 0, 1), 4u);
    EXPECT_EQ(mortonEncode(2, 0, 0), 8u);
    // x = 101, y = 011, z = 110: triples (z y x) per bit from the top: 101 110 011.
    EXPECT_EQ(mortonEncode(5, 3, 6), 0b101'110'011u);
    for (uint32_t b = 0; b < uint32_t(kMortonBitsPerAxis); ++b) {
        EXPECT_EQ(mortonEncode(uint32_t(1) << b, 0, 0), uint64_t(1) << (3 * b));
        EXPECT_EQ(mortonEncode(0, uint32_t(1) << b, 0), uint64_t(1) << (3 * b + 1));
        EXPECT_EQ(mortonEncode(0, 0, uint32_t(1) << b), uint64_t(1) << (3 * b + 2));
    }
}

// Sorting by key visits the cells of every octree level in breadth-first
// (child-index) order: the parents' keys (key >> 3) never decrease.
TEST(Morton, KeyOrderIsTheOctreeOrderAtEveryLevel)
{
    std::vector<uint64_t> keys;
    for (uint32_t z = 0; z < 8; ++z)
        for (uint32_t y = 0; y < 8; ++y)
            for (uint32_t x = 0; x < 8; ++x) keys.push_back(mortonEncode(x, y, z));
    std::sort(keys.begin(), keys.end());
    for (size_t i = 0; i < keys.size(); ++i) ASSERT_EQ(keys[i], uint64_t(i)) << "keys fill 0..511 without gaps";
    for (int level = 1; level <= 3; ++level)
        for (size_t i = 1; i < keys.size(); ++i) ASSERT_LE(keys[i - 1] >> (3 * level), keys[i] >> (3 * level));
}
