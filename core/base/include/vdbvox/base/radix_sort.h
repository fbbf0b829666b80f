// radix_sort.h — a stable, parallel radix sort by an integer key, for the
// large batches of the octree's bulk build and the voxelizer's hits.
//
// Runs on: host (TBB).  The order is the sequential stable sort's for every
// thread count: equal keys keep their input order.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace vdbvox {

namespace radix_detail {

/// Stable LSD radix sort of src[0, n) by keyOf bits [0, bits) into dst,
/// using src as the second buffer; digits of at most 11 bits (histograms stay
/// in L1), as few passes as the bits need.  Serial: called per bucket.
template <class T, class KeyOf>
void localRadixSort(T* src, T* dst, size_t n, int bits, KeyOf keyOf)
{
    const uint64_t keyMask = bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << bits) - 1;
    if (n <= 32 || bits <= 0) { // insertion sort: stable and cheapest for a handful
        for (size_t i = 0; i < n; ++i) {
            const T v = src[i];
            const uint64_t k = keyOf(v) & keyMask;
            size_t j = i;
            for (; j > 0 && (keyOf(dst[j - 1]) & keyMask) > k; --j) dst[j] = dst[j - 1];
            dst[j] = v;
        }
        return;
    }
    const int passes = (bits + 10) / 11;
    const int width = (bits + passes - 1) / passes;
    const size_t buckets = size_t(1) << width;
    size_t count[size_t(1) << 11];
    T* from = src;
    T* to = dst;
    for (int shift = 0; shift < bits; shift += width) {
        std::fill(count, count + buckets, 0);
        for (size_t i = 0; i < n; ++i) ++count[(keyOf(from[i]) >> shift) & (buckets - 1)];
        if (std::find(count, count + buckets, n) != count + buckets) continue; // one digit value
        size_t sum = 0;
        for (size_t d = 0; d < buckets; ++d) sum += std::exchange(count[d], sum);
        for (size_t i = 0; i < n; ++i) to[count[(keyOf(from[i]) >> shift) & (buckets - 1)]++] = from[i];
        std::swap(from, to);
    }
    if (from != dst) std::copy(from, from + n, dst);
}

} // namespace radix_detail

/// Stable radix sort by key: one parallel most-significant-digit pass (11
/// bits below the highest bit in which keys differ) into 2048 buckets, then
/// each bucket — small enough to stay in cache — sorted alone on the rest of
/// its bits, buckets in parallel.  Only the first pass streams through main
/// memory.  The MSD pass splits the items into chunks: every chunk counts its
/// digits, offsets are laid out bucket-major (chunk 0's items of a bucket
/// before chunk 1's) and every chunk scatters its own items, so the result is
/// the sequential stable sort's whatever the thread count: items with equal
/// keys keep their input order.  keyOf(item) returns the uint64_t key.
template <class List, class KeyOf>
void stableRadixSort(List& items, KeyOf keyOf)
{
    using T = typename List::value_type;
    const size_t n = items.size();
    if (n < 2) return;
    constexpr int kDigitBits = 11;
    constexpr size_t kBuckets = size_t(1) << kDigitBits;
    constexpr size_t kMinChunk = size_t(1) << 15;
    // Bits above the highest differing one are equal for every item.
    const uint64_t first = keyOf(items[0]);
    const uint64_t differing = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 1 << 16), uint64_t(0),
        [&](const tbb::blocked_range<size_t>& r, uint64_t acc) {
            for (size_t i = r.begin(); i != r.end(); ++i) acc |= keyOf(items[i]) ^ first;
            return acc;
        },
        [](uint64_t a, uint64_t b) { return a | b; });
    int spanBits = 0;
    while (spanBits < 64 && (differing >> spanBits) != 0) ++spanBits;
    if (spanBits == 0) return; // all keys equal: already in (stable) order
    const int msdShift = std::max(0, spanBits - kDigitBits);
    auto digit = [&](const T& e) { return size_t(keyOf(e) >> msdShift) & (kBuckets - 1); };

    const size_t chunks = std::clamp<size_t>(n / kMinChunk, 1, 32);
    auto chunkBegin = [&](size_t c) { return n * c / chunks; };
    std::vector<std::array<size_t, kBuckets>> counts(chunks);
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
        auto& count = counts[c];
        count.fill(0);
        for (size_t i = chunkBegin(c), e = chunkBegin(c + 1); i < e; ++i) ++count[digit(items[i])];
    });
    std::vector<size_t> bucketStart(kBuckets + 1, 0);
    size_t sum = 0;
    for (size_t b = 0; b < kBuckets; ++b) {
        bucketStart[b] = sum;
        for (size_t c = 0; c < chunks; ++c) sum += std::exchange(counts[c][b], sum);
    }
    bucketStart[kBuckets] = n;
    // Uninitialised on purpose: zero-filling 16 bytes per edit serially
    // would cost as much as the scatter that overwrites them.
    static_assert(std::is_trivially_copyable_v<T>);
    const std::unique_ptr<T[]> scratch(new T[n]);
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
        auto& offset = counts[c];
        for (size_t i = chunkBegin(c), e = chunkBegin(c + 1); i < e; ++i) scratch[offset[digit(items[i])]++] = items[i];
    });
    // Each bucket alone on the bits below the MSD digit, back into items.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, kBuckets, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t b = r.begin(); b != r.end(); ++b) {
            const size_t lo = bucketStart[b], hi = bucketStart[b + 1];
            radix_detail::localRadixSort(scratch.get() + lo, items.data() + lo, hi - lo, msdShift, keyOf);
        }
    });
}

} // namespace vdbvox
