// cmd_info.cpp — `vdbvox info`: what a voxel file holds.  Runs on: host.
#include "cli_util.h"
#include "commands.h"

#include "vdbvox/error.h"
#include "vdbvox/stopwatch.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

namespace vdbvox::cli {

namespace {
struct InfoOptions {
    std::string input;
    bool json = false;
    OpenOptions openOptions;
};

void runInfo(const InfoOptions& o)
{
    Stopwatch sw;
    auto volume = BackendRegistry::global().open(o.input, o.openOptions);
    const double loadMs = sw.milliseconds();
    Statistics s = volume->statistics();
    const DVec3 origin = volume->transform().origin();
    s.add("origin", detail::concat(origin.x, ",", origin.y, ",", origin.z));
    s.add("load_ms", loadMs);
    if (o.json) {
        nlohmann::json j{{"file", o.input}, {"volume", toJson(s)}};
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        printStatistics(o.input, s);
    }
}
} // namespace

void addInfoCommand(CLI::App& app)
{
    auto o = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand("info", "print voxel count, memory, bounds and backend statistics of a file");
    cmd->add_option("input", o->input, "voxel file")->required();
    cmd->add_flag("--json", o->json, "print JSON instead of text");
    addInputOptions(*cmd, o->openOptions);
    cmd->callback([o] { runInfo(*o); });
}

} // namespace vdbvox::cli
