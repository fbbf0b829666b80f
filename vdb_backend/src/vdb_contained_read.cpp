// vdb_contained_read.cpp — OpenVDB's reader in a child process (host; POSIX
// fork, a direct read elsewhere).  See vdb_contained_read.h for why.
#include "vdb_contained_read.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/memory_budget.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <sstream>
#include <string>

#if !defined(_WIN32)
#include <fcntl.h>
#include <fstream>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VDBVOX_HAS_ASAN 1
#endif
#endif
#ifndef VDBVOX_HAS_ASAN
#define VDBVOX_HAS_ASAN 0
#endif

namespace vdbvox {

namespace {

openvdb::GridPtrVecPtr readDirectly(const std::string& path)
{
    openvdb::io::File file(path);
    file.open(/*delayLoad=*/false);
    openvdb::GridPtrVecPtr grids = file.getGrids();
    file.close();
    return grids;
}

/// The child's exit status when it ran out of its memory cap.
constexpr int kOutOfMemoryExit = 4;

std::string damagedSentence(const std::string& path, const std::string& why)
{
    return path + ": cannot read the .vdb (" + why + "); the file may be truncated or corrupted";
}

/// OpenVDB's message as one readable line: a damaged name field can put
/// gigabytes of blanks or binary into it.  Runs of blanks become one, other
/// control bytes '?', and it stops after 300 characters.
std::string printable(const std::string& text)
{
    constexpr size_t kMax = 300;
    std::string out;
    for (size_t i = 0; i < text.size() && out.size() < kMax; ++i) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (std::isspace(c)) {
            if (!out.empty() && out.back() != ' ') out += ' ';
        } else {
            out += (c < 32 || c == 127) ? '?' : char(c);
        }
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    if (out.size() >= kMax) out += "...";
    return out;
}

#if !defined(_WIN32)

/// A private temporary file name, removed when this goes out of scope.
class ScratchFile {
public:
    ScratchFile()
    {
        static std::atomic<unsigned> counter{0};
        std::error_code ec;
        std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
        if (ec) dir = ".";
        mPath = (dir / ("vdbvox-read-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + ".vdb")).string();
    }
    ~ScratchFile()
    {
        std::error_code ec;
        std::filesystem::remove(mPath, ec);
    }
    const std::string& path() const { return mPath; }

private:
    std::string mPath;
};

/// The most memory the reading child may add to what it inherited: what
/// the file can need, not what the machine has.  A damaged length field
/// makes OpenVDB allocate (and zero) gigabytes for a file of kilobytes —
/// fuzzing found 23 KB files that took 11 GB and 30 s before this cap.  A
/// sound .vdb expands by its compression ratio at most (zlib tops out near
/// 1032:1, LZ4/Blosc near 255:1), so 4096 times the file, at least 1 GiB,
/// and never more than the process's memory budget.
uint64_t childMemoryCap(uint64_t fileBytes)
{
    constexpr uint64_t kFloor = uint64_t(1) << 30;
    constexpr uint64_t kExpansion = 4096;
    uint64_t cap = fileBytes > (~uint64_t(0) / kExpansion) ? ~uint64_t(0) : fileBytes * kExpansion;
    cap = std::max(cap, kFloor);
    const uint64_t budget = MemoryBudget::process().limitBytes;
    return budget > 0 ? std::min(cap, std::max(budget, kFloor)) : cap;
}

/// Bytes of the process's address space (first field of /proc/<pid>/statm,
/// in pages), or of its resident set (second field); 0 when unknown.
uint64_t statmBytes(pid_t pid, int field)
{
    std::ifstream in("/proc/" + std::to_string(pid) + "/statm");
    uint64_t size = 0, resident = 0;
    if (!(in >> size >> resident)) return 0;
    return (field == 0 ? size : resident) * uint64_t(sysconf(_SC_PAGESIZE));
}

/// The child's side: read, write the scratch copy, report, never return.
[[noreturn]] void childRead(const std::string& path, const std::string& scratch, int reportFd, uint64_t memoryCap)
{
    // The child's death is the parent's to report: no core file, no
    // OpenVDB assertion text on the user's terminal, Ctrl-C ends it at once.
    const struct rlimit noCore = {0, 0};
    setrlimit(RLIMIT_CORE, &noCore);
    const int devNull = open("/dev/null", O_WRONLY);
    if (devNull >= 0) dup2(devNull, STDERR_FILENO);
    // Default dispositions: a fault ends the child at once, rather than
    // running a crash handler (a sanitizer's, a fuzzer's) on a damaged heap.
    for (const int sig : {SIGINT, SIGTERM, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
#if !defined(__SANITIZE_ADDRESS__) && !VDBVOX_HAS_ASAN
    // The cap (childMemoryCap) on top of the address space the fork gave the
    // child, so an absurd allocation fails at once with std::bad_alloc.
    // (Under ASan the shadow mappings make RLIMIT_AS unusable; the parent's
    // resident-set watchdog in runReadingChild covers both builds.)
    const uint64_t inherited = statmBytes(getpid(), 0);
    if (inherited > 0) {
        const uint64_t room = inherited + memoryCap + (uint64_t(256) << 20);
        const struct rlimit space = {rlim_t(room), rlim_t(room)};
        setrlimit(RLIMIT_AS, &space);
    }
#else
    (void)memoryCap;
#endif
    int code = 0;
    std::string message;
    try {
        const openvdb::GridPtrVecPtr grids = readDirectly(path);
        openvdb::io::File out(scratch);
        out.setCompression(openvdb::io::COMPRESS_NONE);
        out.setGridStatsMetadataEnabled(false); // the stats pass would run TBB after fork()
        out.write(*grids);
        out.close();
    } catch (const std::bad_alloc&) {
        code = kOutOfMemoryExit;
    } catch (const std::exception& e) {
        code = 3;
        message = e.what();
    } catch (...) {
        code = 3;
        message = "an unknown exception";
    }
    message = printable(message);
    for (size_t at = 0; at < message.size();) {
        const ssize_t n = write(reportFd, message.data() + at, message.size() - at);
        if (n <= 0) break;
        at += size_t(n);
    }
    _exit(code); // no atexit handlers, no static destructors: they are the parent's
}

/// CPU ticks the process `pid` has used (user + system), or -1.
long long cpuTicks(pid_t pid)
{
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), {});
    const size_t close = stat.rfind(')'); // the command name may hold spaces
    if (close == std::string::npos) return -1;
    std::istringstream fields(stat.substr(close + 2));
    std::string field;
    long long utime = -1, stime = -1;
    for (int i = 3; fields >> field; ++i) {
        if (i == 14) utime = std::atoll(field.c_str());
        if (i == 15) {
            stime = std::atoll(field.c_str());
            break;
        }
    }
    return utime < 0 || stime < 0 ? -1 : utime + stime;
}

/// One reading child: forks, waits for its report.  Returns false when the
/// child stalled (see kStallPolls) and was killed, so the caller tries
/// again; else sets `status` and `message`.
bool runReadingChild(const std::string& path, const std::string& scratch, uint64_t memoryCap, int& status,
                     std::string& message)
{
    bool overMemory = false;
    int report[2];
    if (pipe(report) != 0) throw Error(path + ": cannot start the .vdb reader (" + std::strerror(errno) + ")");
    const pid_t pid = fork();
    if (pid < 0) {
        close(report[0]);
        close(report[1]);
        throw Error(path + ": cannot start the .vdb reader (" + std::strerror(errno) + ")");
    }
    if (pid == 0) {
        close(report[0]);
        childRead(path, scratch, report[1], memoryCap);
    }
    close(report[1]);
    message.clear();
    char buffer[4096];
    // A child forked while another thread held a lock it then needs (under
    // ASan, the sanitizer allocator's: clang 14's runtime does not take its
    // locks around fork) sleeps forever.  A reader always burns CPU, so a
    // child that used none for 4 s (ASan: a fuzz run has 20 s per input) or 60 s is killed and the read retried.
    // Every kPollMs the child's growth is checked too: beyond memoryCap
    // (over what it had at the first look, which the fork shares with us)
    // it is killed and the file refused.
    constexpr int kPollMs = 100;
    constexpr int kStallPolls = (VDBVOX_HAS_ASAN ? 4 : 60) * 1000 / kPollMs;
    long long lastTicks = -1;
    int idlePolls = 0, polls = 0;
    bool stalled = false;
    const uint64_t startResident = statmBytes(pid, 1);
    for (;;) {
        pollfd fd{report[0], POLLIN, 0};
        const int ready = poll(&fd, 1, kPollMs);
        if (ready < 0 && errno == EINTR) continue;
        if (ready == 0) {
            const uint64_t resident = statmBytes(pid, 1);
            if (startResident > 0 && resident > startResident + memoryCap) {
                kill(pid, SIGKILL);
                overMemory = true;
                break;
            }
            // CPU use is sampled once a second: ticks are 10 ms coarse.
            if (++polls % (1000 / kPollMs) != 0) continue;
            const long long ticks = cpuTicks(pid);
            idlePolls = ticks >= 0 && ticks == lastTicks ? idlePolls + 1000 / kPollMs : 0;
            lastTicks = ticks;
            if (idlePolls >= kStallPolls) {
                kill(pid, SIGKILL);
                stalled = true;
                break;
            }
            continue;
        }
        const ssize_t n = read(report[0], buffer, sizeof buffer);
        if (n > 0) message.append(buffer, size_t(n));
        else if (n < 0 && errno == EINTR) continue;
        else break;
    }
    close(report[0]);
    status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (overMemory) status = kOutOfMemoryExit << 8; // as if it had exited so (WEXITSTATUS)
    return !stalled;
}

#endif

} // namespace

openvdb::GridPtrVecPtr readVdbGridsContained(const std::string& path)
{
#if defined(_WIN32)
    try {
        return readDirectly(path);
    } catch (const std::exception& e) {
        throw Error(damagedSentence(path, printable(e.what())));
    }
#else
    ScratchFile scratch;
    std::error_code sizeError;
    const uintmax_t fileBytes = std::filesystem::file_size(path, sizeError);
    const uint64_t memoryCap = childMemoryCap(sizeError ? 0 : uint64_t(fileBytes));
    int status = 0;
    std::string message;
    bool finished = false;
    for (int attempt = 0; attempt < 3 && !finished; ++attempt) {
        throwIfInterrupted("reading a .vdb");
        finished = runReadingChild(path, scratch.path(), memoryCap, status, message);
    }
    if (!finished)
        throw Error(path + ": the .vdb reader stalled three times (a process that forks while other "
                           "threads hold locks); try again");
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        if (sig == SIGINT || sig == SIGTERM || interruptRequested())
            throw Interrupted("interrupted while reading " + path);
        const char* name = strsignal(sig);
        throw Error(damagedSentence(path, std::string("OpenVDB stopped on it: ") + (name ? name : "a signal") +
                                              " in the reader"));
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == kOutOfMemoryExit)
        throw Error(damagedSentence(
            path, detail::concat("reading it needed more than ", formatBytes(memoryCap), " for a file of ",
                                 formatBytes(sizeError ? 0 : uint64_t(fileBytes)),
                                 " (4096 times the file, at least 1 GiB, at most --max-memory): a damaged size "
                                 "field, or a grid that expands more than any sound .vdb does")));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        if (WIFEXITED(status) && WEXITSTATUS(status) == 3 && !message.empty())
            throw Error(damagedSentence(path, message));
        throw Error(damagedSentence(path, "OpenVDB's reader failed on it (exit status " +
                                              std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")"));
    }
    try {
        return readDirectly(scratch.path());
    } catch (const std::exception& e) {
        // Our own scratch copy: failing here is a resource problem, not the file.
        throw Error(path + ": reading the checked copy of the .vdb failed (" + e.what() + ")");
    }
#endif
}

} // namespace vdbvox
