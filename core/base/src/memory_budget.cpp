// memory_budget.cpp — byte sizes as text, and the process memory budget (host).
#include "vdbvox/base/memory_budget.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/system.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace vdbvox {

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
        throw MemoryLimitError(what + " would need " + formatBytes(bytes) + ", more than the memory limit of " +
                               formatBytes(limitBytes) + " (raise it with --max-memory, or lower the resolution)");
}

} // namespace vdbvox
