// binary_io.cpp — checked reads, atomic writes, checksums (host).
#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/mapped_file.h"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace vdbvox {

namespace fs = std::filesystem;

uint64_t checksum64(const void* data, size_t size, uint64_t seed)
{
    constexpr uint64_t kPrime = 0x100000001b3ull;
    const auto* p = static_cast<const uint8_t*>(data);
    uint64_t h = seed;
    size_t i = 0;
    for (; i + 8 <= size; i += 8) {
        uint64_t w = 0;
        for (int b = 0; b < 8; ++b) w |= uint64_t(p[i + b]) << (8 * b); // little-endian on any host
        h = (h ^ w) * kPrime;
        h ^= h >> 29; // mixes high bits down so word order matters in every bit
    }
    for (; i < size; ++i) h = (h ^ p[i]) * kPrime;
    return h ^ (uint64_t(size) * 0x9e3779b97f4a7c15ull);
}

BinaryReader::BinaryReader(const std::string& path) : BinaryReader(MappedFile::open(path, MappedFile::Mode::Read)) {}

BinaryReader::BinaryReader(std::shared_ptr<const MappedFile> file)
    : mPath(file->path()), mFile(std::move(file)), mData(mFile->data()), mSize(mFile->size())
{}

void BinaryReader::read(void* out, size_t n, const char* what)
{
    if (n > remaining()) {
        fail(mOffset, concatWhat(n, what));
    }
    std::memcpy(out, mData + mOffset, n);
    mOffset += n;
}

std::string BinaryReader::concatWhat(size_t n, const char* what) const
{
    return detail::concat("file truncated: expected ", n, " bytes of ", what, " but only ", remaining(),
                          " remain (file size ", mSize, ")");
}

void BinaryReader::seek(size_t offset)
{
    if (offset > mSize) fail(mOffset, detail::concat("seek to byte ", offset, " past the end of the file"));
    mOffset = offset;
}

void BinaryReader::fail(size_t offset, const std::string& message) const
{
    throw Error(detail::concat(mPath, ": byte ", offset, ": ", message));
}

std::string temporarySiblingPath(const std::string& path)
{
    static std::atomic<unsigned> counter{0};
    static const unsigned salt = std::random_device{}();
    const fs::path p(path);
    // Keep the extension last so libraries that pick a format by it still can.
    const std::string name = "." + p.stem().string() + ".tmp-" + std::to_string(salt % 100000) + "-" +
                             std::to_string(counter++) + p.extension().string();
    return (p.parent_path() / name).string();
}

std::string lowerExtension(const std::string& path)
{
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void replaceFile(const std::string& from, const std::string& to)
{
    std::error_code ec;
    fs::rename(from, to, ec);
    if (ec) {
        fs::remove(from, ec);
        throw FileError(detail::concat(to, ": cannot move the finished file into place (", ec.message(), ")"));
    }
}

void checkWritable(const std::string& path)
{
    const fs::path p(path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw FileError(path + ": the folder '" + dir.string() + "' does not exist (create it first)",
                        FileError::Kind::NotFound);
    if (fs::is_directory(p, ec)) throw FileError(path + ": is a folder, expected a file name");
}

AtomicFileWriter::AtomicFileWriter(const std::string& path) : mPath(path)
{
    checkWritable(path);
    mTempPath = temporarySiblingPath(path);
    mFile = std::fopen(mTempPath.c_str(), "wb");
    if (!mFile)
        throw FileError(detail::concat(path, ": cannot create a file in that folder (", std::strerror(errno), ")"));
}

AtomicFileWriter::~AtomicFileWriter()
{
    if (mFile) std::fclose(mFile);
    if (!mCommitted) {
        std::error_code ec;
        fs::remove(mTempPath, ec);
    }
}

void AtomicFileWriter::write(const void* data, size_t n)
{
    VDBVOX_CHECK(mFile && !mCommitted, mPath, ": write after commit");
    if (n == 0) return;
    if (std::fwrite(data, 1, n, mFile) != n)
        throw FileError(detail::concat(mPath, ": write failed (", std::strerror(errno), ")"));
}

void AtomicFileWriter::commit()
{
    VDBVOX_CHECK(mFile && !mCommitted, mPath, ": commit called twice");
    const bool flushed = std::fflush(mFile) == 0;
    const int err = errno;
    const bool closed = std::fclose(mFile) == 0;
    mFile = nullptr;
    if (!(flushed && closed)) throw FileError(detail::concat(mPath, ": write failed (", std::strerror(err), ")"));
    replaceFile(mTempPath, mPath);
    mCommitted = true;
}

} // namespace vdbvox
