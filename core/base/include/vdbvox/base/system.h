// system.h — the few facts about the machine the tool needs.
//
// Runs on: host.  Thread-safe.  src/system.cpp holds the machine's
// operating-system-specific calls (memory size, CPU name, peak RSS); file
// mappings are in mapped_file.h, signals in interrupt.h, the memory budget
// in memory_budget.h.
#pragma once

#include <cstdint>
#include <string>

namespace vdbvox {

/// Installed physical memory in bytes (0 if it cannot be determined).
uint64_t physicalMemoryBytes();
/// The most resident memory this process has held so far, in bytes (0 if
/// the platform does not say).
uint64_t peakResidentBytes();
/// Hardware threads available to this process (at least 1).
int hardwareThreads();
/// Whether this CPU runs AVX2 code (x86-64 only; false elsewhere).
bool cpuHasAvx2();
/// Whether this CPU runs AVX-512 F, DQ, BW and VL (the render lanes' 16-wide copy).
bool cpuHasAvx512();
/// CPU model name, e.g. "AMD EPYC 9654" ("unknown" if not available).
std::string cpuModelName();
/// Starts `program` with `argument` (looked up on PATH, no shell between:
/// the argument is never interpreted) and does not wait for it.  False when
/// it could not be started.
bool startDetached(const std::string& program, const std::string& argument);

} // namespace vdbvox
