// memory_budget.h — the limit large allocations are checked against before
// they are made, and the byte sizes users type and read.
//
// Runs on: host.  The process budget is one atomic value: set once by the
// tool (--max-memory), read from any thread.
#pragma once

#include <cstdint>
#include <string>

namespace vdbvox {

/// Parses "512M", "8G", "1.5GiB", "1000000" (bytes) into bytes: units B, K, M,
/// G, T (binary, with or without "B"/"iB", any case).  Throws UsageError for
/// anything else, for zero, negative or non-finite values, and above 1.8e19.
uint64_t parseByteSize(const std::string& text);
/// "1.50 GiB", "12.0 MiB", "512 B".
std::string formatBytes(uint64_t bytes);

/// The memory budget large allocations are checked against (default: half of
/// physical memory; 4 GiB when that is unknown).
struct MemoryBudget {
    uint64_t limitBytes = 0; ///< 0: no limit
    static MemoryBudget defaultBudget();
    /// The budget loaders check before allocating what a file's header asks
    /// for (a binvox run list can describe 16 GiB in 8 MB); the tool sets it
    /// from --max-memory.  Initially defaultBudget().
    static MemoryBudget process();
    static void setProcess(const MemoryBudget& budget);
    /// Throws vdbvox::Error "<what> would need X, more than the memory limit Y" when over.
    void require(uint64_t bytes, const std::string& what) const;
};

} // namespace vdbvox
