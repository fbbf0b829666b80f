// bench_util.h — the benchmark suite's measuring conventions: warm-up, N
// repetitions, median and spread, the machine, and a checksum of the result
// verified before any time is reported.  Runs on: host.
#pragma once

#include "vdbvox/base/stopwatch.h"
#include "vdbvox/base/system.h"
#include "vdbvox/base/memory_budget.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace vdbvox::bench {

struct Timing {
    double medianMs = 0.0;
    double minMs = 0.0;
    double maxMs = 0.0;
    int repetitions = 0;
    /// (max - min) / median, in percent: the spread of the repetitions.
    double spreadPercent() const { return medianMs > 0.0 ? 100.0 * (maxMs - minMs) / medianMs : 0.0; }
};

/// Median, extremes and count of timed samples (milliseconds; not empty).
inline Timing timingOf(std::vector<double> ms)
{
    std::sort(ms.begin(), ms.end());
    Timing t;
    t.repetitions = int(ms.size());
    t.medianMs = ms[ms.size() / 2];
    t.minMs = ms.front();
    t.maxMs = ms.back();
    return t;
}

/// Runs fn `warmup` times untimed, then `reps` times timed.
inline Timing measure(const std::function<void()>& fn, int warmup, int reps)
{
    for (int i = 0; i < warmup; ++i) fn();
    std::vector<double> ms;
    for (int i = 0; i < reps; ++i) {
        Stopwatch sw;
        fn();
        ms.push_back(sw.milliseconds());
    }
    return timingOf(std::move(ms));
}

/// Times several ways of doing one job against each other: `rounds` rounds
/// that run each way once, in order (after `warmup` such rounds untimed), so
/// that a machine whose speed drifts over minutes — a shared virtual machine
/// does, up to 2x in an hour — slows every way alike and their ratio holds.
/// One Timing per way, in the order given.
inline std::vector<Timing> measureInterleaved(const std::vector<std::function<void()>>& ways, int warmup, int rounds)
{
    for (int i = 0; i < warmup; ++i)
        for (const auto& fn : ways) fn();
    std::vector<std::vector<double>> ms(ways.size());
    for (int i = 0; i < rounds; ++i)
        for (size_t w = 0; w < ways.size(); ++w) {
            Stopwatch sw;
            ways[w]();
            ms[w].push_back(sw.milliseconds());
        }
    std::vector<Timing> timings;
    for (std::vector<double>& samples : ms) timings.push_back(timingOf(std::move(samples)));
    return timings;
}

/// True when the command line asks for the quick preset (small sizes, for CI).
inline bool quickPreset(int argc, char** argv)
{
    for (int i = 1; i < argc; ++i)
        if (std::strcmp(argv[i], "--quick") == 0) return true;
    const char* env = std::getenv("VDBVOX_BENCH_QUICK");
    return env && std::strcmp(env, "1") == 0;
}

/// The value of `--threads N` (default 2: the CI machine's cores).
inline int threadsArgument(int argc, char** argv, int fallback = 2)
{
    for (int i = 1; i + 1 < argc; ++i)
        if (std::strcmp(argv[i], "--threads") == 0) return std::atoi(argv[i + 1]);
    return fallback;
}

/// The value of `--res A,B,...` (resolutions to run instead of the preset's),
/// or `fallback` when absent.
inline std::vector<int> resolutionsArgument(int argc, char** argv, std::vector<int> fallback)
{
    for (int i = 1; i + 1 < argc; ++i) {
        if (std::strcmp(argv[i], "--res") != 0) continue;
        std::vector<int> out;
        for (const char* p = argv[i + 1]; *p;) {
            char* end = nullptr;
            const long v = std::strtol(p, &end, 10);
            if (end == p || v < 1 || v > 65536) {
                std::fprintf(stderr, "--res expects resolutions like 256,512 (got '%s')\n", argv[i + 1]);
                std::exit(2);
            }
            out.push_back(int(v));
            p = *end == ',' ? end + 1 : end;
        }
        return out;
    }
    return fallback;
}

/// DATA_DIR/meshes/stanford/<relative> for benchmarks run as `NAME DATA_DIR`
/// (exits with the usage when DATA_DIR is missing).  The file itself may be
/// absent: the caller skips then, saying so.
inline std::string sharedMeshPath(int argc, char** argv, const char* benchmark, const std::string& relative)
{
    if (argc < 2 || argv[1][0] == '-') {
        std::fprintf(stderr, "usage: %s DATA_DIR [--quick]\n", benchmark);
        std::exit(2);
    }
    return std::string(argv[1]) + "/meshes/stanford/" + relative;
}

inline bool fileExists(const std::string& path)
{
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f) std::fclose(f);
    return f != nullptr;
}

inline void printMachine()
{
    std::printf("machine: %s, %d hardware threads, %s memory\n", cpuModelName().c_str(), hardwareThreads(),
                formatBytes(physicalMemoryBytes()).c_str());
}

/// Fails the benchmark (non-zero exit) when a result check does not hold.
inline void require(bool ok, const std::string& what)
{
    if (!ok) {
        std::fprintf(stderr, "benchmark check failed: %s\n", what.c_str());
        std::exit(1);
    }
}

} // namespace vdbvox::bench
