// interrupt.cpp — the SIGINT/SIGTERM flag (host).
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/error.h"

#include <atomic>
#include <csignal>
#include <mutex>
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

namespace {
std::mutex gScopeMutex;
int gScopeCount = 0;
#if !defined(_WIN32)
struct sigaction gPreviousAction;
#else
void (*gPreviousHandler)(int) = SIG_DFL;
#endif
} // namespace

ScopedInterruptHandler::ScopedInterruptHandler()
{
    const std::lock_guard<std::mutex> lock(gScopeMutex);
    if (gScopeCount++ > 0) return;
    gInterrupted.store(false);
#if !defined(_WIN32)
    struct sigaction ours = {};
    ours.sa_handler = onInterruptSignal;
    sigemptyset(&ours.sa_mask);
    sigaction(SIGINT, &ours, &gPreviousAction);
#else
    gPreviousHandler = std::signal(SIGINT, onInterruptSignal);
#endif
}

ScopedInterruptHandler::~ScopedInterruptHandler()
{
    const std::lock_guard<std::mutex> lock(gScopeMutex);
    if (--gScopeCount > 0) return;
#if !defined(_WIN32)
    sigaction(SIGINT, &gPreviousAction, nullptr);
#else
    std::signal(SIGINT, gPreviousHandler);
#endif
}

void throwIfInterrupted(const char* what)
{
    if (interruptRequested()) throw Interrupted(std::string("interrupted while ") + what + "; no output was written");
}

} // namespace vdbvox
