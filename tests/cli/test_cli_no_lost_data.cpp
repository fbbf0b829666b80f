// test_cli_no_lost_data.cpp — outputs are never half written or lost: a
// failing write keeps the old file, a killed or interrupted run leaves no
// temporary file and no truncated output (POSIX only: it needs fork/kill).
#include "cli/cli_runner.h"
#include "test_util.h"

#include <chrono>
#include <string>
#include <vector>

#if !defined(_WIN32)
using namespace vdbvox::test;

// A write that fails part way (the file-size limit here; a full disk alike)
// leaves the previous output as it was and no temporary file.
TEST(CliNoLostData, FailedWriteKeepsTheOldOutput)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("out.vxd")) << "the previous, complete output";
    // SIGXFSZ ignored: write() then fails with EFBIG instead of killing the process.
    const RunResult r = runTool("generate sphere --res 128 -o out.vxd", dir, "trap '' XFSZ; ulimit -f 256;");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("out.vxd"), std::string::npos) << r.output;
    EXPECT_EQ(contents(dir.file("out.vxd")), "the previous, complete output");
    EXPECT_TRUE(temporaryFiles(dir).empty());
}

// Killed outright in the middle of writing (no chance to clean up): the
// output is the old one; only a temporary sibling may remain, never a
// truncated output.
TEST(CliNoLostData, KilledMidWriteNeverTruncatesTheOutput)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("big.vxd")) << "the previous, complete output";
    bool sawWriting = false;
    for (int attempt = 0; attempt < 3 && !sawWriting; ++attempt) {
        const pid_t pid = spawnTool({"generate", "box", "--res", "320", "-o", "big.vxd"}, dir);
        // Kill as soon as the temporary file has data in it.  Polled until
        // the run ends (not for a fixed count: under ASan on a loaded
        // machine the generation before the write can take 20 s).
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
        while (!sawWriting && std::chrono::steady_clock::now() < deadline) {
            for (const auto& t : temporaryFiles(dir)) {
                std::error_code ec;
                if (std::filesystem::file_size(t, ec) > 0 && !ec) sawWriting = true;
            }
            if (!sawWriting) usleep(500);
            int status = 0;
            if (!sawWriting && waitpid(pid, &status, WNOHANG) == pid) break; // finished first
        }
        kill(pid, SIGKILL);
        waitExit(pid);
        if (!sawWriting) std::ofstream(dir.file("big.vxd")) << "the previous, complete output"; // it won the race
    }
    ASSERT_TRUE(sawWriting) << "the write was never caught in progress";
    EXPECT_EQ(contents(dir.file("big.vxd")), "the previous, complete output");
}

// Ctrl-C during long work: the tool stops at its next check, removes its
// temporary files, keeps the old output and exits with 130.
TEST(CliNoLostData, InterruptStopsCleanlyWithExitCode130)
{
    vdbvox::test::TempDir dir;
    std::ofstream(dir.file("n.mxo")) << "the previous, complete output";
    const pid_t pid =
        spawnTool({"generate", "noise", "--res", "512", "--param", "octaves=8", "-o", "n.mxo"}, dir, true);
    // Interrupt once the generation has visibly started (its handler is installed by then).
    for (int i = 0; i < 4000 && contents(dir.file("log.txt")).find("generating [") == std::string::npos; ++i)
        usleep(5000);
    kill(pid, SIGINT);
    const int code = waitExit(pid);
    const std::string log = contents(dir.file("log.txt"));
    ASSERT_EQ(code, 130) << log;
    EXPECT_NE(log.find("interrupted while generating"), std::string::npos) << log;
    EXPECT_EQ(contents(dir.file("n.mxo")), "the previous, complete output");
    EXPECT_TRUE(temporaryFiles(dir).empty());
}
#endif
