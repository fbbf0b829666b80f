// mapped_file.h — the bytes of a whole file, read-only: memory-mapped where
// the platform allows, read into memory where it does not.
//
// Runs on: host.  Immutable after open(); data() may be read from any thread.
//
// Why: a 4096^3 octree file is hundreds of megabytes.  Reading it copies
// every byte twice (kernel to a buffer, buffer to the volume) before the
// first pixel; a mapping lets the volume use the page cache's copy in place,
// and pages nobody touches are never read.
//
// The one hazard of a mapping is a file that another program truncates
// while it is mapped: reading a page past the new end raises SIGBUS, which
// would kill the process.  (Our own writers never truncate in place: they
// write a temporary file and rename it, which leaves a mapped inode whole.)
// While any MappedFile is alive, a process-wide SIGBUS handler recognises
// addresses inside live mappings and maps a zero page over the faulting one,
// so the read sees zeros instead; the mapping counts it, and
// pagesLostToTruncation() lets the caller say that the file changed under
// it.  A SIGBUS anywhere else is passed to the handler that was installed
// before (or the default action).  Consumers must therefore treat mapped
// bytes as untrusted while they validate them, exactly as they treat bytes
// read from disk, and must stay memory-safe if validated bytes later turn to
// zeros (the octree's traversal does: zero masks are empty nodes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

class MappedFile {
public:
    enum class Mode {
        Map,  ///< map when possible, else read
        Read, ///< always read into memory
    };

    /// Opens `path`; throws vdbvox::FileError naming it when it cannot be
    /// opened or read.  An empty file gives size() 0 and is never mapped.
    /// VDBVOX_MMAP=0 in the environment makes every Map a Read.
    static std::shared_ptr<const MappedFile> open(const std::string& path, Mode mode = Mode::Map);

    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    const std::string& path() const { return mPath; }
    const uint8_t* data() const { return mMapped ? mMapped : mRead.data(); }
    size_t size() const { return mSize; }
    /// True when data() is a mapping of the file, false when it is a copy.
    bool mapped() const { return mMapped != nullptr; }
    /// Pages that read as zeros because the file shrank under the mapping.
    uint64_t pagesLostToTruncation() const;

private:
    MappedFile() = default;

    std::string mPath;
    size_t mSize = 0;
    const uint8_t* mMapped = nullptr; ///< the mapping, or null when read
    size_t mMappedBytes = 0;          ///< length of the mapping (whole pages)
    int mSlot = -1;                   ///< this mapping's entry in the SIGBUS table
    std::vector<uint8_t> mRead;       ///< the file's bytes when not mapped
};

} // namespace vdbvox
