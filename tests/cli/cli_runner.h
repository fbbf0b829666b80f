// cli_runner.h — running the real vdbvox binary (VDBVOX_EXE) from the CLI
// tests: its exit code and output, and on POSIX a child process to kill or
// interrupt mid-work.  Test-only, host.
#pragma once

#include "test_util.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#if !defined(_WIN32)
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

namespace vdbvox::test {

struct RunResult {
    int exitCode = -1;
    std::string output; ///< stdout and stderr together
};

/// Runs the tool in `dir`; `env` ("NAME=value ...") is set for it alone.
inline RunResult runTool(const std::string& args, const vdbvox::test::TempDir& dir, const std::string& env = "")
{
    const std::string log = dir.file("log.txt");
    const std::string cmd =
        "cd \"" + dir.path().string() + "\" && " + env + " \"" VDBVOX_EXE "\" " + args + " > \"" + log + "\" 2>&1";
    const int status = std::system(cmd.c_str());
    RunResult r;
#if defined(_WIN32)
    r.exitCode = status;
#else
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
#endif
    std::ifstream in(log);
    r.output.assign(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(log);
    return r;
}

/// A closed UV sphere 2 units wide around the origin, as OBJ (our own geometry).
inline void writeSphereObj(const std::string& path)
{
    const Mesh m = uvSphere(DVec3(0.0), 1.0, 24, 48);
    std::ofstream out(path);
    for (const auto& p : m.positions) out << "v " << p.x << ' ' << p.y << ' ' << p.z << "\n";
    for (const auto& t : m.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << "\n";
}

/// The `section` ("volume" or "mesh") of `vdbvox info FILE --json` (a test
/// failure when it does not exit 0).
inline nlohmann::json infoJson(const std::string& file, const TempDir& dir, const char* section = "volume")
{
    const RunResult r = runTool("info " + file + " --json", dir);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return nlohmann::json::parse(r.output)[section];
}

#if !defined(_WIN32)
/// Files in `dir` whose names mark them as our temporary siblings.
inline std::vector<std::string> temporaryFiles(const vdbvox::test::TempDir& dir)
{
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
    return out;
}

inline std::string contents(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Starts the tool in `dir` with `args`, output to log.txt; returns its pid.
/// `progress` forces the progress bar on, so a test can see the work start.
inline pid_t spawnTool(const std::vector<std::string>& args, const vdbvox::test::TempDir& dir, bool progress = false)
{
    const pid_t pid = fork();
    if (pid == 0) {
        if (chdir(dir.path().c_str()) != 0) _exit(127);
        if (progress) setenv("VDBVOX_PROGRESS", "always", 1);
        const int fd = open("log.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> argv{const_cast<char*>(VDBVOX_EXE)};
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(VDBVOX_EXE, argv.data());
        _exit(127);
    }
    return pid;
}

inline int waitExit(pid_t pid)
{
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
#endif

} // namespace vdbvox::test
