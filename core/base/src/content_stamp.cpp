// content_stamp.cpp — the process's stamp counter (host).
#include "vdbvox/base/content_stamp.h"

#include <atomic>

namespace vdbvox {

uint64_t newContentStamp()
{
    // 64 bits at one stamp per nanosecond last 584 years: no wrap to 0.
    static std::atomic<uint64_t> next{1};
    return next.fetch_add(1, std::memory_order_relaxed);
}

} // namespace vdbvox
