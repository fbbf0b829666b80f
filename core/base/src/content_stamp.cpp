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

namespace {
std::atomic<void (*)(uint64_t)> gRetiredHook{nullptr};
} // namespace

void retireContentStamp(uint64_t stamp)
{
    if (stamp == 0) return;
    if (void (*hook)(uint64_t) = gRetiredHook.load(std::memory_order_acquire)) hook(stamp);
}

void setContentRetiredHook(void (*hook)(uint64_t))
{
    gRetiredHook.store(hook, std::memory_order_release);
}

} // namespace vdbvox
