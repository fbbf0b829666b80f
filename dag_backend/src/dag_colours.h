// dag_colours.h — lossless compression of the DAG's cell colours (rank order).
//
// Runs on: host (TBB).  Layout in views/dag_layout.h: a sorted palette of the
// distinct colours; with more than one, a 64-bit descriptor per block of
// kDagColourBlock ranks, each block choosing the smaller of two codings —
// a local palette (its distinct palette indices, then one local index per
// entry: runs and few-colour regions cost a few bits) or direct palette
// indices — and one bit stream holding the blocks' data back to back.  A
// one-colour model keeps its palette entry and nothing else.  Deterministic:
// the same colours give the same bytes.
#pragma once

#include <cstdint>
#include <vector>

namespace vdbvox::dag {

struct EncodedColours {
    std::vector<uint32_t> palette;
    uint32_t paletteBits = 0;
    std::vector<uint64_t> blocks;
    std::vector<uint32_t> stream; ///< ends with one zero padding word (when blocks exist)
};

/// Smallest w with 2^w >= n (0 for n <= 1).
inline uint32_t bitsFor(uint64_t n)
{
    uint32_t w = 0;
    while ((uint64_t(1) << w) < n) ++w;
    return w;
}

EncodedColours encodeColours(const uint32_t* colours, uint64_t count);

} // namespace vdbvox::dag
