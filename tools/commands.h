// commands.h — the vdbvox subcommands; one file each (cmd_*.cpp).
//
// Runs on: host.  Each add*Command registers its CLI11 subcommand; the
// callback throws vdbvox::Error (exit 1) or vdbvox::UsageError (exit 2).
#pragma once

#include <CLI/CLI.hpp>

namespace vdbvox::cli {

/// A command that has reported its own failure (e.g. `batch`, whose jobs'
/// errors are on stdout) and ends with this exit code.
struct ExitStatus {
    int code;
};

void addGenerateCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addInfoCommand(CLI::App& app);
void addConvertCommand(CLI::App& app);
void addDemoCommand(CLI::App& app);
void addAnimateCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addBatchCommand(CLI::App& app);
void addViewCommand(CLI::App& app);

} // namespace vdbvox::cli
