// system.cpp — machine facts: memory, threads, CPU name.
// Runs on: host.  The machine's facts; file mappings are in mapped_file.cpp
// and signals in interrupt.cpp.
#include "vdbvox/base/system.h"

#include <fstream>
#include <thread>

#if defined(_WIN32)
#define NOMINMAX
#include <windows.h>
#else
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;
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

uint64_t peakResidentBytes()
{
#if defined(_WIN32)
    return 0;
#else
    struct rusage usage;
    if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
#if defined(__APPLE__)
    return uint64_t(usage.ru_maxrss); // bytes on macOS
#else
    return uint64_t(usage.ru_maxrss) * 1024; // KiB on Linux
#endif
#endif
}

int hardwareThreads()
{
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : int(n);
}

bool cpuHasAvx2()
{
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

bool cpuHasAvx512()
{
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
#else
    return false;
#endif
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

bool startDetached(const std::string& program, const std::string& argument)
{
#if defined(_WIN32)
    (void)program;
    (void)argument;
    return false;
#else
    pid_t pid = 0;
    std::string p = program, a = argument;
    char* argv[] = {p.data(), a.data(), nullptr};
    if (posix_spawnp(&pid, p.c_str(), nullptr, nullptr, argv, environ) != 0) return false;
    // Reaped by a thread of its own, so no zombie is left while we run.
    std::thread([pid] {
        int status = 0;
        waitpid(pid, &status, 0);
    }).detach();
    return true;
#endif
}

} // namespace vdbvox
