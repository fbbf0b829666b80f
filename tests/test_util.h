// test_util.h — helpers shared by the test files: temporary folders, shared
// data paths, small volumes.  Runs on: host.
#pragma once

#include "vdbvox/base/error.h"
#include "vdbvox/base/math.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/volume/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace vdbvox::test {

/// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
public:
    TempDir()
    {
        std::random_device rd;
        mPath = std::filesystem::temp_directory_path() /
                ("vdbvox-test-" + std::to_string(rd()) + "-" + std::to_string(rd()));
        std::filesystem::create_directories(mPath);
    }
    ~TempDir()
    {
        std::error_code ec;
        std::filesystem::remove_all(mPath, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    std::string file(const std::string& name) const { return (mPath / name).string(); }
    const std::filesystem::path& path() const { return mPath; }
    /// Number of entries in the folder (to prove no stray temp files remain).
    size_t entryCount() const
    {
        size_t n = 0;
        for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(mPath)) ++n;
        return n;
    }

private:
    std::filesystem::path mPath;
};

/// Pixels that differ between two images of the same size, with the first
/// difference described in `first` (for a readable failure message).
template <class Img>
size_t countDifferentPixels(const Img& a, const Img& b, std::string* first = nullptr)
{
    size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const auto& p = a.at(x, y);
            const auto& q = b.at(x, y);
            if (p == q) continue;
            if (n == 0 && first) {
                *first = "pixel (" + std::to_string(x) + "," + std::to_string(y) + "): (" + std::to_string(p.x) + "," +
                         std::to_string(p.y) + "," + std::to_string(p.z) + "," + std::to_string(p.w) + ") vs (" +
                         std::to_string(q.x) + "," + std::to_string(q.y) + "," + std::to_string(q.z) + "," +
                         std::to_string(q.w) + ")";
            }
            ++n;
        }
    return n;
}

/// The error message of opening `path` through the registry (fails the test
/// when the file opens).
inline std::string openError(const std::string& path)
{
    try {
        BackendRegistry::global().open(path);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << path << " opened although it is broken";
    return {};
}

/// Path of a file under ../shared/data, or "" when the folder is absent.
inline std::string sharedData(const std::string& relative)
{
    const std::filesystem::path p = std::filesystem::path(VDBVOX_SHARED_DATA_DIR) / relative;
    return std::filesystem::exists(p) ? p.string() : std::string();
}

inline /// A UV sphere of radius r around c as an indexed closed mesh (our own code).
    Mesh
    uvSphere(const DVec3& c, double r, int rings, int segments, bool inward = false)
{
    Mesh m;
    m.positions.push_back(c + DVec3(0, r, 0));
    for (int i = 1; i < rings; ++i) {
        const double th = kPi * i / rings;
        for (int j = 0; j < segments; ++j) {
            const double ph = 2 * kPi * j / segments;
            m.positions.push_back(c +
                                  r * DVec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
        }
    }
    m.positions.push_back(c - DVec3(0, r, 0));
    const uint32_t south = uint32_t(m.positions.size() - 1);
    auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
    auto add = [&](uint32_t a, uint32_t b, uint32_t d) {
        m.triangles.push_back(inward ? std::array<uint32_t, 3>{a, d, b} : std::array<uint32_t, 3>{a, b, d});
    };
    for (int j = 0; j < segments; ++j) add(0, ring(1, j + 1), ring(1, j));
    for (int i = 1; i < rings - 1; ++i)
        for (int j = 0; j < segments; ++j) {
            add(ring(i, j), ring(i, j + 1), ring(i + 1, j));
            add(ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j));
        }
    for (int j = 0; j < segments; ++j) add(south, ring(rings - 1, j), ring(rings - 1, j + 1));
    m.triangleMaterial.assign(m.triangles.size(), -1);
    return m;
}

/// An axis-aligned box [lo, hi] as 6 quads in OBJ (exercises polygon fans).
/// The message of the vdbvox::Error `f` throws ("" and a test failure when it throws none).
template <class F>
std::string errorOf(F&& f)
{
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no error was thrown";
    return {};
}

/// The bytes of a file ("" when it cannot be read).
inline std::string readFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void writeBoxObj(const std::string& path, const DVec3& lo, const DVec3& hi, const std::string& extra = "")
{
    std::ofstream out(path);
    out << extra;
    for (int i = 0; i < 8; ++i)
        out << "v " << (i & 1 ? hi.x : lo.x) << ' ' << (i & 2 ? hi.y : lo.y) << ' ' << (i & 4 ? hi.z : lo.z) << "\n";
    out << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
}

} // namespace vdbvox::test

/// Declares `var` as the path of ../shared/data/`rel`, or skips the test with
/// a message naming the file when it is not there (rule: shared data is
/// optional for the test run, never copied into the repository).
#define REQUIRE_SHARED(var, rel)                                                                                       \
    const std::string var = ::vdbvox::test::sharedData(rel);                                                           \
    if (var.empty()) GTEST_SKIP() << "../shared/data/" << rel << " is not present"
