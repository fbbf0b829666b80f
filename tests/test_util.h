// test_util.h — helpers shared by the test files: temporary folders, shared
// data paths, small volumes.  Runs on: host.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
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

/// Path of a file under ../shared/data, or "" when the folder is absent.
inline std::string sharedData(const std::string& relative)
{
    const std::filesystem::path p = std::filesystem::path(VDBVOX_SHARED_DATA_DIR) / relative;
    return std::filesystem::exists(p) ? p.string() : std::string();
}

} // namespace vdbvox::test
