// mapped_file.cpp — MappedFile: mmap with a SIGBUS guard on POSIX, reading
// elsewhere (host).  The project's only memory-mapping calls.
#include "vdbvox/base/mapped_file.h"

#include "vdbvox/base/error.h"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#if defined(__unix__) || defined(__APPLE__)
#define VDBVOX_HAVE_MMAP 1
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#else
#define VDBVOX_HAVE_MMAP 0
#endif

namespace vdbvox {

namespace fs = std::filesystem;

#if VDBVOX_HAVE_MMAP
namespace {

/// The live mappings the SIGBUS handler may repair.  A fixed table of
/// atomics: the handler can read it without locks or allocation.  When every
/// slot is taken, further files are read instead of mapped.
struct MappingSlot {
    std::atomic<bool> taken{false};
    std::atomic<uintptr_t> begin{0}, end{0};
    std::atomic<uint64_t> lost{0};
};
constexpr int kSlots = 64;
MappingSlot gSlots[kSlots];
struct sigaction gPrevious;
uintptr_t gPageSize = 4096;
std::once_flag gInstallOnce;

void onSigbus(int sig, siginfo_t* info, void* context)
{
    const uintptr_t address = reinterpret_cast<uintptr_t>(info->si_addr);
    for (MappingSlot& slot : gSlots) {
        const uintptr_t begin = slot.begin.load(std::memory_order_acquire);
        const uintptr_t end = slot.end.load(std::memory_order_acquire);
        if (begin == 0 || address < begin || address >= end) continue;
        // Ours: a page past the end of a file that shrank.  A private zero
        // page over it makes the faulting read return zeros when it resumes.
        void* page = reinterpret_cast<void*>(address & ~(gPageSize - 1));
        if (mmap(page, size_t(gPageSize), PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0) != MAP_FAILED) {
            slot.lost.fetch_add(1, std::memory_order_relaxed);
            return;
        }
    }
    // Not ours: whoever handled SIGBUS before us, else the default action
    // (resuming re-executes the faulting access, which then ends the process).
    if ((gPrevious.sa_flags & SA_SIGINFO) && gPrevious.sa_sigaction) {
        gPrevious.sa_sigaction(sig, info, context);
        return;
    }
    if (gPrevious.sa_handler != SIG_DFL && gPrevious.sa_handler != SIG_IGN) {
        gPrevious.sa_handler(sig);
        return;
    }
    signal(SIGBUS, SIG_DFL);
}

void installSigbusHandler()
{
    std::call_once(gInstallOnce, [] {
        const long page = sysconf(_SC_PAGESIZE);
        if (page > 0) gPageSize = uintptr_t(page);
        struct sigaction action;
        std::memset(&action, 0, sizeof action);
        action.sa_sigaction = &onSigbus;
        action.sa_flags = SA_SIGINFO | SA_NODEFER;
        sigemptyset(&action.sa_mask);
        sigaction(SIGBUS, &action, &gPrevious);
    });
}

int claimSlot()
{
    for (int i = 0; i < kSlots; ++i) {
        bool expected = false;
        if (gSlots[i].taken.compare_exchange_strong(expected, true)) return i;
    }
    return -1;
}

} // namespace
#endif

std::shared_ptr<const MappedFile> MappedFile::open(const std::string& path, Mode mode)
{
    std::error_code ec;
    if (!fs::exists(path, ec)) throw FileError(path + ": no such file", FileError::Kind::NotFound);
    if (!fs::is_regular_file(path, ec)) throw FileError(path + ": not a regular file");
    std::shared_ptr<MappedFile> file(new MappedFile());
    file->mPath = path;
#if VDBVOX_HAVE_MMAP
    static const bool mappingAllowed = [] {
        const char* v = std::getenv("VDBVOX_MMAP");
        return !(v && std::string(v) == "0");
    }();
    if (mode == Mode::Map && mappingAllowed) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) throw FileError(detail::concat(path, ": cannot open for reading (", std::strerror(errno), ")"));
        struct stat st;
        if (fstat(fd, &st) != 0) {
            const int err = errno;
            ::close(fd);
            throw FileError(detail::concat(path, ": cannot determine the file size (", std::strerror(err), ")"));
        }
        const size_t size = size_t(st.st_size);
        const int slot = size > 0 ? claimSlot() : -1;
        if (slot >= 0) {
            installSigbusHandler();
            int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
            flags |= MAP_POPULATE; // the caller validates every byte: fault the pages in one batch
#endif
            void* p = mmap(nullptr, size, PROT_READ, flags, fd, 0);
            if (p != MAP_FAILED) {
                file->mMapped = static_cast<const uint8_t*>(p);
                file->mSize = size;
                file->mMappedBytes = (size + gPageSize - 1) & ~(gPageSize - 1);
                file->mSlot = slot;
                MappingSlot& s = gSlots[slot];
                s.lost.store(0, std::memory_order_relaxed);
                s.end.store(reinterpret_cast<uintptr_t>(p) + file->mMappedBytes, std::memory_order_release);
                s.begin.store(reinterpret_cast<uintptr_t>(p), std::memory_order_release);
                ::close(fd); // the mapping keeps the file
                return file;
            }
            gSlots[slot].taken.store(false); // mapping refused (a special file system): read instead
        }
        ::close(fd);
    }
#else
    (void)mode;
#endif
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(detail::concat(path, ": cannot open for reading (", std::strerror(errno), ")"));
    const auto size = fs::file_size(path, ec);
    if (ec) throw FileError(detail::concat(path, ": cannot determine the file size (", ec.message(), ")"));
    file->mRead.resize(size_t(size));
    if (size > 0) in.read(reinterpret_cast<char*>(file->mRead.data()), std::streamsize(size));
    if (size_t(in.gcount()) != file->mRead.size()) throw FileError(path + ": short read (the file changed while read)");
    file->mSize = file->mRead.size();
    return file;
}

MappedFile::~MappedFile()
{
#if VDBVOX_HAVE_MMAP
    if (mMapped) {
        MappingSlot& s = gSlots[mSlot];
        s.begin.store(0, std::memory_order_release);
        s.end.store(0, std::memory_order_release);
        munmap(const_cast<uint8_t*>(mMapped), mMappedBytes);
        s.taken.store(false, std::memory_order_release);
    }
#endif
}

uint64_t MappedFile::pagesLostToTruncation() const
{
#if VDBVOX_HAVE_MMAP
    if (mMapped) return gSlots[mSlot].lost.load(std::memory_order_relaxed);
#endif
    return 0;
}

} // namespace vdbvox
