// system.cpp — machine facts (memory, threads, CPU name) and byte-size text.
// Runs on: host.  The only file of the project with platform-specific calls.
#include "vdbvox/system.h"
#include "vdbvox/error.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>

#if defined(_WIN32)
#define NOMINMAX
#include <windows.h>
#else
#include <unistd.h>
#endif

namespace vdbvox {

uint64_t physicalMemoryBytes()
{
#if defined(_WIN32)
    MEMORYSTATUSEX status;
    status.dwLength = sizeof(status);
    return GlobalMemoryStatusEx(&status) ? uint64_t(status.ullTotalPhys) : 0;
#else
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long pageSize = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : 0;
#endif
}

int hardwareThreads()
{
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : int(n);
}

std::string cpuModelName()
{
#if defined(_WIN32)
    return "unknown";
#else
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) {
                std::string name = line.substr(colon + 1);
                name.erase(0, name.find_first_not_of(" \t"));
                return name;
            }
        }
    }
    return "unknown";
#endif
}

uint64_t parseByteSize(const std::string& text)
{
    size_t pos = 0;
    double value = 0.0;
    try {
        value = std::stod(text, &pos);
    } catch (const std::exception&) {
        throw UsageError("'" + text + "' is not a size: expected a number with an optional unit, e.g. 512M or 8G");
    }
    std::string unit = text.substr(pos);
    std::transform(unit.begin(), unit.end(), unit.begin(), [](unsigned char c) { return char(std::toupper(c)); });
    double scale = 1.0;
    if (unit.empty() || unit == "B") scale = 1.0;
    else if (unit == "K" || unit == "KB" || unit == "KIB") scale = 1024.0;
    else if (unit == "M" || unit == "MB" || unit == "MIB") scale = 1024.0 * 1024.0;
    else if (unit == "G" || unit == "GB" || unit == "GIB") scale = 1024.0 * 1024.0 * 1024.0;
    else if (unit == "T" || unit == "TB" || unit == "TIB") scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
    else throw UsageError("'" + text + "': unknown size unit '" + unit + "' (use B, K, M, G or T)");
    if (!(value > 0.0) || !std::isfinite(value) || value * scale > 1.8e19)
        throw UsageError("'" + text + "' is not a positive size");
    return uint64_t(value * scale);
}

std::string formatBytes(uint64_t bytes)
{
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
    double v = double(bytes);
    int u = 0;
    while (v >= 1024.0 && u < 5) {
        v /= 1024.0;
        ++u;
    }
    char buf[32];
    if (u == 0) std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
    else std::snprintf(buf, sizeof buf, v < 10.0 ? "%.2f %s" : "%.1f %s", v, units[u]);
    return buf;
}

MemoryBudget MemoryBudget::defaultBudget()
{
    const uint64_t phys = physicalMemoryBytes();
    MemoryBudget b;
    b.limitBytes = phys > 0 ? phys / 2 : (uint64_t(4) << 30);
    return b;
}

namespace {
std::atomic<uint64_t> gProcessLimit{~uint64_t(0)}; // ~0: not set yet, use the default
}

MemoryBudget MemoryBudget::process()
{
    const uint64_t limit = gProcessLimit.load();
    if (limit != ~uint64_t(0)) return MemoryBudget{limit};
    return defaultBudget();
}

void MemoryBudget::setProcess(const MemoryBudget& budget)
{
    gProcessLimit.store(budget.limitBytes);
}

void MemoryBudget::require(uint64_t bytes, const std::string& what) const
{
    if (limitBytes != 0 && bytes > limitBytes)
        throw Error(what + " would need " + formatBytes(bytes) + ", more than the memory limit of " +
                    formatBytes(limitBytes) + " (raise it with --max-memory, or lower the resolution)");
}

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
