// bench_results.h — a benchmark's results as named tables: each row prints as
// aligned text while the benchmark runs (for people) and, with the others,
// goes to <VDBVOX_BENCH_RESULTS>/<benchmark>.json at the end (for
// scripts/bench_report.py, which makes docs/BENCHMARKS.md, the CSV files and
// the plots).  Without that variable only the text is printed.
// Runs on: host.
#pragma once

#include "bench_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/system.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <deque>
#include <string>
#include <variant>
#include <vector>

namespace vdbvox::bench {

/// One cell: nothing (not measured), an integer, a number or a text.
using Cell = std::variant<std::monostate, long long, double, std::string>;

inline std::string formatCell(const Cell& c)
{
    if (std::holds_alternative<std::monostate>(c)) return "-";
    if (const auto* i = std::get_if<long long>(&c)) return std::to_string(*i);
    if (const auto* s = std::get_if<std::string>(&c)) return *s;
    const double v = std::get<double>(c);
    char buf[32];
    const double a = std::fabs(v);
    std::snprintf(buf, sizeof buf, a >= 100.0 ? "%.1f" : (a >= 1.0 ? "%.2f" : "%.3f"), v);
    return buf;
}

inline nlohmann::json cellJson(const Cell& c)
{
    if (std::holds_alternative<std::monostate>(c)) return nullptr;
    if (const auto* i = std::get_if<long long>(&c)) return *i;
    if (const auto* s = std::get_if<std::string>(&c)) return *s;
    return std::get<double>(c);
}

class Table {
public:
    Table(std::string name, std::string caption, std::vector<std::string> columns)
        : mName(std::move(name)), mCaption(std::move(caption)), mColumns(std::move(columns))
    {
        for (const std::string& c : mColumns) mWidths.push_back(std::max<int>(10, int(c.size())));
        std::printf("\n%s\n", mCaption.c_str());
        for (size_t i = 0; i < mColumns.size(); ++i) std::printf("%*s ", mWidths[i], mColumns[i].c_str());
        std::printf("\n");
    }

    /// Prints the row and keeps it; the cell count must match the columns.
    void row(std::vector<Cell> cells)
    {
        require(cells.size() == mColumns.size(), "table " + mName + ": a row has " + std::to_string(cells.size()) +
                                                     " cells for " + std::to_string(mColumns.size()) + " columns");
        for (size_t i = 0; i < cells.size(); ++i) std::printf("%*s ", mWidths[i], formatCell(cells[i]).c_str());
        std::printf("\n");
        std::fflush(stdout);
        mRows.push_back(std::move(cells));
    }

    nlohmann::json json() const
    {
        nlohmann::json rows = nlohmann::json::array();
        for (const auto& r : mRows) {
            nlohmann::json row = nlohmann::json::array();
            for (const Cell& c : r) row.push_back(cellJson(c));
            rows.push_back(std::move(row));
        }
        return {{"name", mName}, {"caption", mCaption}, {"columns", mColumns}, {"rows", std::move(rows)}};
    }

private:
    std::string mName, mCaption;
    std::vector<std::string> mColumns;
    std::vector<int> mWidths;
    std::vector<std::vector<Cell>> mRows;
};

/// A benchmark's record: machine, date, preset, settings, tables.
class Results {
public:
    Results(std::string benchmark, int argc, char** argv) : mBenchmark(std::move(benchmark))
    {
        mQuick = quickPreset(argc, argv);
        printMachine();
    }

    bool quick() const { return mQuick; }

    /// A setting of the run (mesh, resolution, threads, ...), kept with the results.
    void setting(const std::string& key, const Cell& value) { mSettings[key] = cellJson(value); }
    /// A skipped part, with the reason (printed and kept).
    void skipped(const std::string& what, const std::string& why)
    {
        std::printf("%s: skipped: %s\n", what.c_str(), why.c_str());
        mSkipped.push_back({{"what", what}, {"why", why}});
    }

    /// The whole benchmark skipped (e.g. its shared mesh is absent): the
    /// record says why, so the report shows the gap instead of losing it.
    int skip(const std::string& why)
    {
        skipped(mBenchmark, why);
        return finish();
    }

    Table& table(std::string name, std::string caption, std::vector<std::string> columns)
    {
        return mTables.emplace_back(std::move(name), std::move(caption), std::move(columns));
    }

    /// Writes the JSON record when VDBVOX_BENCH_RESULTS names a folder
    /// (atomically: a crashed run never leaves half a file).  Returns 0.
    int finish() const
    {
        const char* dir = std::getenv("VDBVOX_BENCH_RESULTS");
        if (!dir || !*dir) return 0;
        nlohmann::json tables = nlohmann::json::array();
        for (const Table& t : mTables) tables.push_back(t.json());
        char date[32];
        const std::time_t now = std::time(nullptr);
        std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
        const nlohmann::json record = {{"benchmark", mBenchmark},
                                       {"preset", mQuick ? "quick" : "full"},
                                       {"date", date},
                                       {"machine",
                                        {{"cpu", cpuModelName()},
                                         {"hardware_threads", hardwareThreads()},
                                         {"memory_bytes", physicalMemoryBytes()}}},
                                       {"settings", mSettings},
                                       {"skipped", mSkipped},
                                       {"tables", std::move(tables)}};
        const std::string path = std::string(dir) + "/" + mBenchmark + ".json";
        try {
            AtomicFileWriter out(path);
            const std::string text = record.dump(1);
            out.write(text.data(), text.size());
            out.commit();
        } catch (const Error& e) {
            std::fprintf(stderr, "%s: cannot write %s: %s\n", mBenchmark.c_str(), path.c_str(), e.what());
            return 1;
        }
        std::printf("\nresults: %s\n", path.c_str());
        return 0;
    }

private:
    std::string mBenchmark;
    bool mQuick = false;
    nlohmann::json mSettings = nlohmann::json::object();
    nlohmann::json mSkipped = nlohmann::json::array();
    std::deque<Table> mTables; // deque: references returned by table() stay valid
};

} // namespace vdbvox::bench
