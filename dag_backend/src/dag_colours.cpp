// dag_colours.cpp — palette + per-block index coding of the DAG's colours (host).
#include "dag_colours.h"

#include "vdbvox/base/error.h"
#include "vdbvox/views/dag_layout.h"

#include <algorithm>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

namespace vdbvox::dag {

namespace {

/// Appends `width` bits of `value` to a little-endian bit stream.
class BitWriter {
public:
    explicit BitWriter(std::vector<uint32_t>& words) : mWords(words) {}
    void put(uint32_t value, uint32_t width)
    {
        if (width == 0) return;
        const uint64_t word = mBit >> 5;
        const uint32_t shift = uint32_t(mBit & 31u);
        while (mWords.size() < word + 2) mWords.push_back(0u);
        const uint64_t v = uint64_t(value) << shift;
        mWords[word] |= uint32_t(v);
        mWords[word + 1] |= uint32_t(v >> 32);
        mBit += width;
    }
    uint64_t bit() const { return mBit; }

private:
    std::vector<uint32_t>& mWords;
    uint64_t mBit = 0;
};

/// How one block is coded: its distinct palette indices (ascending) and
/// which coding is smaller.
struct BlockPlan {
    uint32_t locals[kDagColourBlock];
    uint32_t localCount = 0;
    uint32_t width = 0; ///< local index width
    bool direct = false;
};

} // namespace

EncodedColours encodeColours(const uint32_t* colours, uint64_t count)
{
    EncodedColours out;
    if (count == 0) return out;
    {
        std::vector<uint32_t> sorted(colours, colours + count);
        tbb::parallel_sort(sorted.begin(), sorted.end());
        sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
        out.palette = std::move(sorted);
    }
    out.paletteBits = bitsFor(out.palette.size());
    if (out.palette.size() == 1) return out; // a one-colour model: the palette says it all

    const uint64_t blockCount = (count + kDagColourBlock - 1) / kDagColourBlock;
    // Palette indices of every entry, then each block's plan, in parallel.
    std::vector<uint32_t> index(count);
    tbb::parallel_for(uint64_t(0), count, [&](uint64_t i) {
        index[i] = uint32_t(std::lower_bound(out.palette.begin(), out.palette.end(), colours[i]) - out.palette.begin());
    });
    std::vector<BlockPlan> plans(blockCount);
    const uint32_t pbits = out.paletteBits;
    tbb::parallel_for(uint64_t(0), blockCount, [&](uint64_t b) {
        BlockPlan& p = plans[b];
        const uint64_t begin = b * kDagColourBlock;
        const uint32_t n = uint32_t(std::min<uint64_t>(kDagColourBlock, count - begin));
        std::copy(index.begin() + int64_t(begin), index.begin() + int64_t(begin + n), p.locals);
        std::sort(p.locals, p.locals + n);
        p.localCount = uint32_t(std::unique(p.locals, p.locals + n) - p.locals);
        p.width = bitsFor(p.localCount);
        const uint64_t localBits = uint64_t(p.localCount) * pbits + uint64_t(n) * p.width;
        p.direct = uint64_t(n) * pbits < localBits;
    });
    out.blocks.resize(blockCount);
    BitWriter w(out.stream);
    for (uint64_t b = 0; b < blockCount; ++b) {
        const BlockPlan& p = plans[b];
        const uint64_t begin = b * kDagColourBlock;
        const uint32_t n = uint32_t(std::min<uint64_t>(kDagColourBlock, count - begin));
        VDBVOX_CHECK(w.bit() <= DagBlock::kOffsetMask, "colour stream exceeds 2^40 bits");
        uint64_t d = w.bit();
        if (p.direct) {
            d |= DagBlock::kDirect | (uint64_t(pbits) << DagBlock::kWidthShift);
            for (uint32_t i = 0; i < n; ++i) w.put(index[begin + i], pbits);
        } else {
            d |= (uint64_t(p.width) << DagBlock::kWidthShift) | (uint64_t(p.localCount - 1) << DagBlock::kLocalShift);
            for (uint32_t k = 0; k < p.localCount; ++k) w.put(p.locals[k], pbits);
            for (uint32_t i = 0; i < n; ++i) {
                const uint32_t local =
                    uint32_t(std::lower_bound(p.locals, p.locals + p.localCount, index[begin + i]) - p.locals);
                w.put(local, p.width);
            }
        }
        out.blocks[b] = d;
    }
    // Exactly the words the bits need, plus the padding word the reader's
    // two-word loads rely on.
    out.stream.resize(size_t((w.bit() + 31) / 32) + 1, 0u);
    return out;
}

} // namespace vdbvox::dag
