// statistics.cpp — look-up and human formatting of Statistics entries (host).
#include "vdbvox/base/statistics.h"
#include "vdbvox/base/memory_budget.h"

#include <cstdio>

namespace vdbvox {

const Statistics::Value* Statistics::find(const std::string& key) const
{
    for (const Entry& e : mEntries)
        if (e.key == key) return &e.value;
    return nullptr;
}

namespace {
bool endsWith(const std::string& s, const char* suffix)
{
    const std::string suf(suffix);
    return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}
} // namespace

std::string formatStatistic(const Statistics::Entry& entry)
{
    if (const auto* i = std::get_if<int64_t>(&entry.value)) {
        if (endsWith(entry.key, "_bytes") && *i >= 0) return formatBytes(uint64_t(*i));
        return std::to_string(*i);
    }
    auto number = [](double d) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.4g", d);
        return std::string(buf);
    };
    if (const auto* d = std::get_if<double>(&entry.value)) return number(*d);
    if (const auto* b = std::get_if<bool>(&entry.value)) return *b ? "yes" : "no";
    if (const auto* list = std::get_if<std::vector<int64_t>>(&entry.value)) {
        std::string out;
        for (int64_t v : *list) out += (out.empty() ? "" : ", ") + std::to_string(v);
        return out;
    }
    if (const auto* list = std::get_if<std::vector<double>>(&entry.value)) {
        std::string out;
        for (double v : *list) out += (out.empty() ? "" : ", ") + number(v);
        return out;
    }
    return std::get<std::string>(entry.value);
}

} // namespace vdbvox
