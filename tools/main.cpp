// main.cpp — the vdbvox command-line tool: parses, dispatches, maps errors to
// exit codes (0 success, 1 failed work, 2 bad usage).  Runs on: host.
#include "commands.h"

#include "vdbvox/error.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv)
{
    CLI::App app{"vdbvox — sparse voxel toolkit: generate, convert, inspect and render voxel volumes"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "vdbvox 0.1.0");
    vdbvox::cli::registerBackends();
    vdbvox::cli::addGenerateCommand(app);
    vdbvox::cli::addRenderCommand(app);
    vdbvox::cli::addInfoCommand(app);
    vdbvox::cli::addDemoCommand(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // CLI11 runs subcommand callbacks inside parse(); our errors arrive below.
        std::fprintf(stderr, "vdbvox: %s\nRun 'vdbvox --help' or 'vdbvox <command> --help'.\n", e.what());
        return 2;
    } catch (const vdbvox::UsageError& e) {
        std::fprintf(stderr, "vdbvox: %s\n", e.what());
        return 2;
    } catch (const vdbvox::Error& e) {
        std::fprintf(stderr, "vdbvox: error: %s\n", e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "vdbvox: error: out of memory (try a lower resolution or --max-memory)\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdbvox: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
