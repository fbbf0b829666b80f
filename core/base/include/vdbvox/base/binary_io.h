// binary_io.h — checked binary reading, atomic file writing and checksums.
//
// Runs on: host.  Every reader of a file format of ours goes through
// BinaryReader, which refuses to read past the end and reports byte offsets;
// every writer goes through AtomicFileWriter, so a failed run never leaves a
// half-written file nor destroys the previous one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// 64-bit checksum of a byte range (FNV-1a over 64-bit little-endian words,
/// then the tail bytes): fast enough for GiB payloads, catches truncation,
/// bit flips and reordering.  Not cryptographic.
uint64_t checksum64(const void* data, size_t size, uint64_t seed = 0xcbf29ce484222325ull);

class MappedFile;

/// A whole file's bytes (read into memory, or a mapping: base/mapped_file.h)
/// with bounds-checked accessors.
class BinaryReader {
public:
    /// Opens and reads `path`; throws vdbvox::Error naming the file if it cannot.
    explicit BinaryReader(const std::string& path);
    /// Over a file already opened (mapped or read); shares it.
    explicit BinaryReader(std::shared_ptr<const MappedFile> file);

    const std::string& path() const { return mPath; }
    size_t size() const { return mSize; }
    size_t offset() const { return mOffset; }
    size_t remaining() const { return mSize - mOffset; }
    const uint8_t* data() const { return mData; }
    /// The file behind data(), for a caller that keeps using its bytes.
    const std::shared_ptr<const MappedFile>& file() const { return mFile; }

    /// Reads `n` bytes; throws "<path>: truncated at byte X: expected N bytes of <what>".
    void read(void* out, size_t n, const char* what);
    template <class T>
    T readPod(const char* what)
    {
        T v;
        read(&v, sizeof(T), what);
        return v;
    }
    void seek(size_t offset);
    /// Throws "<path>: byte <offset>: <message>".
    [[noreturn]] void fail(size_t offset, const std::string& message) const;

private:
    std::string concatWhat(size_t n, const char* what) const;

    std::string mPath;
    std::shared_ptr<const MappedFile> mFile;
    const uint8_t* mData = nullptr;
    size_t mSize = 0;
    size_t mOffset = 0;
};

/// Writes to "<path>.tmp-XXXX" in the same folder and renames it over `path`
/// on commit().  Destroyed without commit, it removes the temporary file.
class AtomicFileWriter {
public:
    explicit AtomicFileWriter(const std::string& path);
    ~AtomicFileWriter();
    AtomicFileWriter(const AtomicFileWriter&) = delete;
    AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

    const std::string& path() const { return mPath; }
    const std::string& tempPath() const { return mTempPath; }
    void write(const void* data, size_t n);
    template <class T>
    void writePod(const T& v)
    {
        write(&v, sizeof(T));
    }
    /// Flushes, closes and renames; throws vdbvox::Error on any failure.
    void commit();

private:
    std::string mPath;
    std::string mTempPath;
    std::FILE* mFile = nullptr;
    bool mCommitted = false;
};

/// A temporary path beside `path`, unique within this process (for writers
/// that must hand a file name to a library, e.g. OpenImageIO).
std::string temporarySiblingPath(const std::string& path);
/// The extension of `path`, lower-case, with the dot ("" when it has none).
std::string lowerExtension(const std::string& path);
/// Renames `from` over `to` (replacing it); throws vdbvox::Error.
void replaceFile(const std::string& from, const std::string& to);
/// Throws a sentence naming the folder when `path` cannot be created there.
void checkWritable(const std::string& path);

} // namespace vdbvox
