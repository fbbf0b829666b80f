// main.cpp — the vdbvox command-line tool: parses, dispatches, maps errors to
// exit codes (0 success, 1 failed work, 2 bad usage, 130 interrupted; batch
// adds 3 and 4 for failed jobs), every
// message behind one prefix, "vdbvox: error: ".  Runs on: host.
#include "backends.h"
#include "commands.h"
#include "flag_rules.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv)
{
    CLI::App app{"vdbvox — sparse voxel toolkit: generate, convert, inspect and render voxel volumes"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "vdbvox 0.1.0");
    vdbvox::registerAllBackends();
    vdbvox::installInterruptHandler();
    vdbvox::cli::addGenerateCommand(app);
    vdbvox::cli::addRenderCommand(app);
    vdbvox::cli::addInfoCommand(app);
    vdbvox::cli::addConvertCommand(app);
    vdbvox::cli::addDemoCommand(app);
    vdbvox::cli::addAnimateCommand(app);
    vdbvox::cli::addCompareCommand(app);
    vdbvox::cli::addBatchCommand(app);
    vdbvox::cli::addViewCommand(app);
    vdbvox::cli::verifyFlagRules(app); // a flag without a rule is a bug in this build: fail every run

    // CLI11 reports an unknown first word as a missing subcommand; name it instead.
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        std::string names;
        for (const CLI::App* sub : app.get_subcommands({})) {
            known = known || sub->get_name() == argv[1];
            names += (names.empty() ? "" : ", ") + sub->get_name();
        }
        if (!known) {
            std::fprintf(stderr, "vdbvox: error: unknown command '%s' (known: %s)\n", argv[1], names.c_str());
            return 2;
        }
    }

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
        std::fprintf(stderr, "vdbvox: error: %s\nRun 'vdbvox --help' or 'vdbvox <command> --help'.\n", e.what());
        return 2;
    } catch (const vdbvox::cli::ExitStatus& e) {
        return e.code;
    } catch (const vdbvox::Interrupted& e) {
        std::fprintf(stderr, "vdbvox: error: %s\n", e.what());
        return 130; // the shell's convention for SIGINT
    } catch (const vdbvox::UsageError& e) {
        std::fprintf(stderr, "vdbvox: error: %s\n", e.what());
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
