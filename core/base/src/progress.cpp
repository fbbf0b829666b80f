// progress.cpp — the throttled stderr progress bar (host).
#include "vdbvox/base/progress.h"
#include "vdbvox/base/interrupt.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(_WIN32)
#include <io.h>
#define VDBVOX_ISATTY(fd) _isatty(fd)
#else
#include <unistd.h>
#define VDBVOX_ISATTY(fd) isatty(fd)
#endif

namespace vdbvox {

namespace {

int64_t nowNs()
{
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

enum class Policy { Auto, Always, Never };

Policy policy()
{
    const char* v = std::getenv("VDBVOX_PROGRESS");
    if (v && std::strcmp(v, "always") == 0) return Policy::Always;
    if (v && std::strcmp(v, "never") == 0) return Policy::Never;
    return Policy::Auto;
}

constexpr int64_t kQuietStartNs = 1'000'000'000; // nothing for work under a second
thread_local bool tQuiet = false;                // Progress::QuietScope
constexpr int64_t kRedrawNs = 100'000'000;

} // namespace

Progress::Progress(std::string label, uint64_t total) : mLabel(std::move(label)), mTotal(total), mStartNs(nowNs())
{
    const Policy p = policy();
    mAlways = p == Policy::Always;
    mEnabled = !tQuiet && (mAlways || (p == Policy::Auto && VDBVOX_ISATTY(2)));
    mNextDrawNs = mStartNs + (p == Policy::Always ? 0 : kQuietStartNs);
}

Progress::QuietScope::QuietScope() : mWasQuiet(tQuiet)
{
    tQuiet = true;
}

Progress::QuietScope::~QuietScope()
{
    tQuiet = mWasQuiet;
}

Progress::~Progress()
{
    // An unfinished bar (an error unwinding) still ends its line, so the
    // error message starts on a fresh one.
    if (mDrawn && !mFinished) std::fputc('\n', stderr);
}

void Progress::advance(uint64_t n)
{
    mDone.fetch_add(n, std::memory_order_relaxed);
    throwIfInterrupted(mLabel.c_str());
    if (!mEnabled) return;
    const int64_t now = nowNs();
    int64_t next = mNextDrawNs.load(std::memory_order_relaxed);
    if (now < next || !mNextDrawNs.compare_exchange_strong(next, now + kRedrawNs)) return;
    draw(false);
}

void Progress::finish()
{
    if (mFinished) return;
    mDone.store(mTotal);
    if (mEnabled && (mDrawn || mAlways)) draw(true);
    mFinished = true;
}

void Progress::draw(bool final)
{
    std::unique_lock<std::mutex> lock(mDrawing, std::try_to_lock);
    if (!lock.owns_lock()) return;
    const uint64_t done = std::min(mDone.load(std::memory_order_relaxed), mTotal);
    const double fraction = mTotal ? double(done) / double(mTotal) : 1.0;
    constexpr int kWidth = 30;
    char bar[kWidth + 1];
    const int filled = int(fraction * kWidth);
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    const double seconds = double(nowNs() - mStartNs) * 1e-9;
    std::fprintf(stderr, "\r%s [%s] %3d%% %.1fs%s", mLabel.c_str(), bar, int(fraction * 100.0 + 1e-9), seconds,
                 final ? "\n" : "");
    std::fflush(stderr);
    mDrawn = true;
}

} // namespace vdbvox
