// interrupt.cpp — the SIGINT/SIGTERM flag (host).
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/error.h"

#include <atomic>
#include <csignal>
#include <string>

namespace vdbvox {

namespace {
std::atomic<bool> gInterrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void onInterruptSignal(int signal)
{
    if (gInterrupted.exchange(true)) {
        // Second signal: the user means it.  Default action, re-raised.
        std::signal(signal, SIG_DFL);
        std::raise(signal);
    }
}
} // namespace

void installInterruptHandler()
{
    std::signal(SIGINT, onInterruptSignal);
#if !defined(_WIN32)
    std::signal(SIGTERM, onInterruptSignal);
#endif
}

bool interruptRequested()
{
    return gInterrupted.load(std::memory_order_relaxed);
}

void setInterruptRequested(bool value)
{
    gInterrupted.store(value);
}

void throwIfInterrupted(const char* what)
{
    if (interruptRequested()) throw Interrupted(std::string("interrupted while ") + what + "; no output was written");
}

} // namespace vdbvox
