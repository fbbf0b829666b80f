// system.h — the few facts about the machine the tool needs, behind one file
// (src/system.cpp holds the only platform-specific calls of the project).
//
// Runs on: host.  Thread-safe.
#pragma once

#include <cstdint>
#include <string>

namespace vdbvox {

/// Installed physical memory in bytes (0 if it cannot be determined).
uint64_t physicalMemoryBytes();
/// Hardware threads available to this process (at least 1).
int hardwareThreads();
/// CPU model name, e.g. "AMD EPYC 9654" ("unknown" if not available).
std::string cpuModelName();

/// Ctrl-C / SIGTERM: the first signal sets a flag that long loops poll
/// (throwIfInterrupted), so the work unwinds, temporary files are removed and
/// no output is replaced; a second signal ends the process at once.
void installInterruptHandler();
bool interruptRequested();
/// Throws vdbvox::Interrupted ("interrupted while <what>") once a signal arrived.
void throwIfInterrupted(const char* what);
/// For tests: raise or clear the flag as a signal would.
void setInterruptRequested(bool value);

/// Parses "512M", "8G", "1.5GiB", "1000000" (bytes) into bytes; throws UsageError.
uint64_t parseByteSize(const std::string& text);
/// "1.50 GiB", "12.0 MiB", "512 B".
std::string formatBytes(uint64_t bytes);

/// The memory budget large allocations are checked against (default: half of
/// physical memory; 4 GiB when that is unknown).
struct MemoryBudget {
    uint64_t limitBytes = 0;
    static MemoryBudget defaultBudget();
    /// The budget loaders check before allocating what a file's header asks
    /// for (a binvox run list can describe 16 GiB in 8 MB); the tool sets it
    /// from --max-memory.  Initially defaultBudget().
    static MemoryBudget process();
    static void setProcess(const MemoryBudget& budget);
    /// Throws vdbvox::Error "<what> would need X, more than the --max-memory limit Y" when over.
    void require(uint64_t bytes, const std::string& what) const;
};

} // namespace vdbvox
