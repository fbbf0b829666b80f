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

/// Path of a file under ../shared/data, or "" when the folder is absent.
inline std::string sharedData(const std::string& relative)
{
    const std::filesystem::path p = std::filesystem::path(VDBVOX_SHARED_DATA_DIR) / relative;
    return std::filesystem::exists(p) ? p.string() : std::string();
}

} // namespace vdbvox::test
