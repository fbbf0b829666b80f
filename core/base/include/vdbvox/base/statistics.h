// statistics.h — ordered key/value statistics, printed to the terminal or JSON.
//
// Runs on: host.  Backends and renderers describe themselves with it, so the
// tool prints and serialises every backend the same way without knowing them.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace vdbvox {

class Statistics {
public:
    /// Numbers, text, yes/no, and short lists of numbers (coordinates,
    /// dimensions: JSON arrays, "x, y, z" in text).
    using Value = std::variant<int64_t, double, std::string, bool, std::vector<int64_t>, std::vector<double>>;
    struct Entry {
        std::string key; ///< snake_case; a unit suffix where one applies (_ms, _bytes)
        Value value;
    };

    void add(std::string key, int64_t v) { mEntries.push_back({std::move(key), v}); }
    void add(std::string key, uint64_t v) { mEntries.push_back({std::move(key), int64_t(v)}); }
    void add(std::string key, int v) { mEntries.push_back({std::move(key), int64_t(v)}); }
    void add(std::string key, double v) { mEntries.push_back({std::move(key), v}); }
    void add(std::string key, std::string v) { mEntries.push_back({std::move(key), std::move(v)}); }
    void add(std::string key, const char* v) { mEntries.push_back({std::move(key), std::string(v)}); }
    void add(std::string key, bool v) { mEntries.push_back({std::move(key), v}); }
    void add(std::string key, std::vector<int64_t> v) { mEntries.push_back({std::move(key), std::move(v)}); }
    void add(std::string key, std::vector<double> v) { mEntries.push_back({std::move(key), std::move(v)}); }
    void append(const Statistics& other)
    {
        mEntries.insert(mEntries.end(), other.mEntries.begin(), other.mEntries.end());
    }

    const std::vector<Entry>& entries() const { return mEntries; }
    /// The value of `key`, or nullptr.
    const Value* find(const std::string& key) const;

private:
    std::vector<Entry> mEntries;
};

/// Human-readable rendering of a value (bytes get KiB/MiB, doubles 3 significant digits).
std::string formatStatistic(const Statistics::Entry& entry);

} // namespace vdbvox
