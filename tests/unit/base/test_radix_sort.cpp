// test_radix_sort.cpp — the stable parallel radix sort against std::stable_sort.
#include "vdbvox/base/radix_sort.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

using namespace vdbvox;

namespace {

/// A key and the item's input position: equal keys must keep their order.
struct Item {
    uint64_t key;
    uint32_t position;
};

std::vector<Item> randomItems(size_t n, uint64_t keyMask, uint32_t seed)
{
    std::mt19937_64 rng(seed);
    std::vector<Item> items(n);
    for (size_t i = 0; i < n; ++i) items[i] = {rng() & keyMask, uint32_t(i)};
    return items;
}

void expectSortedLikeStableSort(std::vector<Item> items, int threads)
{
    std::vector<Item> expected = items;
    std::stable_sort(expected.begin(), expected.end(), [](const Item& a, const Item& b) { return a.key < b.key; });
    tbb::task_arena arena(threads);
    arena.execute([&] { stableRadixSort(items, [](const Item& e) { return e.key; }); });
    ASSERT_EQ(items.size(), expected.size());
    for (size_t i = 0; i < items.size(); ++i) {
        ASSERT_EQ(items[i].key, expected[i].key) << "at " << i;
        ASSERT_EQ(items[i].position, expected[i].position) << "equal keys reordered at " << i;
    }
}

} // namespace

// Sizes below, at and above the serial cut-offs (32 items: insertion sort; one
// chunk of 32 K; many chunks), key widths from a few bits (many ties) to all 64.
TEST(RadixSort, EqualsTheSequentialStableSort)
{
    for (const size_t n :
         {size_t(0), size_t(1), size_t(2), size_t(31), size_t(33), size_t(5000), size_t(40000), size_t(300000)})
        for (const uint64_t mask : {uint64_t(0x7), uint64_t(0xffff), uint64_t(0xffffffffffull), ~uint64_t(0)})
            for (const int threads : {1, 2}) {
                SCOPED_TRACE(testing::Message() << n << " items, key mask " << mask << ", " << threads << " threads");
                expectSortedLikeStableSort(randomItems(n, mask, uint32_t(n) + uint32_t(mask)), threads);
            }
}

// Keys that agree in their high bits exercise the search for the highest
// differing bit; keys that are all equal must leave the input untouched.
TEST(RadixSort, CommonHighBitsAndAllEqualKeys)
{
    std::vector<Item> shifted = randomItems(70000, 0xfff, 9);
    for (Item& e : shifted) e.key |= uint64_t(0xabcd) << 40;
    expectSortedLikeStableSort(shifted, 2);
    std::vector<Item> same = randomItems(50000, 0, 3);
    const std::vector<Item> before = same;
    stableRadixSort(same, [](const Item& e) { return e.key; });
    for (size_t i = 0; i < same.size(); ++i) ASSERT_EQ(same[i].position, before[i].position);
}
