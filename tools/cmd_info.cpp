// cmd_info.cpp — `vdbvox info`: what a voxel file holds.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"

#include "vdbvox/base/error.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/closed_mesh.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

namespace vdbvox::cli {

namespace {
struct InfoOptions {
    std::string input;
    bool json = false;
    std::string maxMemory;
    OpenOptions openOptions;
};

/// Meshes: counts, bounds, colours and whether they bound a solid.
Statistics meshStatistics(const std::string& path, double& loadMs)
{
    Stopwatch sw;
    const Mesh mesh = loadMesh(path);
    loadMs = sw.milliseconds();
    Statistics s;
    s.add("kind", mesh.isPointCloud() ? "point cloud" : "triangle mesh");
    s.add("vertices", uint64_t(mesh.positions.size()));
    s.add("triangles", uint64_t(mesh.triangles.size()));
    s.add("skipped_degenerate_triangles", mesh.skippedTriangles);
    DVec3 lo, hi;
    mesh.bounds(lo, hi);
    s.add("bounds_min", std::vector<double>{lo.x, lo.y, lo.z});
    s.add("bounds_max", std::vector<double>{hi.x, hi.y, hi.z});
    if (mesh.isPointCloud()) {
        s.add("points", uint64_t(mesh.positions.size()));
        s.add("normals", mesh.normals.empty() ? "no (convert --solid needs them)" : "yes");
    }
    s.add("materials", uint64_t(mesh.materials.size()));
    s.add("vertex_colours", mesh.vertexColours.empty() ? "no" : "yes");
    if (mesh.isPointCloud()) {
        for (const std::string& w : mesh.warnings) s.add("warning", w);
        return s;
    }
    const ClosedMeshCheck closed = checkClosedMesh(mesh);
    s.add("closed", closed.problem().empty());
    s.add("closed_reason",
          closed.problem().empty()
              ? "every edge is shared by two consistently oriented triangles (convert --solid works, "
                "by exact parity)"
              : closed.problemWithExamples() +
                    "; convert --solid decides its inside by winding number (--solid=exact refuses it)");
    for (const std::string& w : mesh.warnings) s.add("warning", w);
    return s;
}

void runInfo(const CLI::App& cmd, const InfoOptions& o)
{
    checkFlags(cmd, inputFacets(o.input), "describing " + describeInput(o.input));
    requireInputFile(o.input);
    if (isMeshFile(o.input)) {
        double loadMs = 0.0;
        Statistics s = meshStatistics(o.input, loadMs);
        s.add("load_ms", loadMs);
        if (o.json) std::printf("%s\n", nlohmann::json{{"file", o.input}, {"mesh", toJson(s)}}.dump(2).c_str());
        else printStatistics(o.input, s);
        return;
    }
    Stopwatch sw;
    auto volume = BackendRegistry::global().open(o.input, o.openOptions);
    const double loadMs = sw.milliseconds();
    Statistics s = volume->statistics();
    volume->requireSourceIntact();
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
    CLI::App* cmd = app.add_subcommand(
        "info", "print voxel count, memory, bounds and backend statistics of a voxel file "
                "(.vxd .mxo .svdag .vdb .nvdb .binvox .vox), or the counts and closedness of a mesh");
    cmd->add_option("input", o->input, "voxel or mesh file")->required();
    cmd->add_flag("--json", o->json, "print JSON instead of text");
    addInputOptions(*cmd, o->openOptions);
    addMemoryOption(*cmd, o->maxMemory);
    flagRules(*cmd).always("input");
    flagRules(*cmd).always("--json");
    cmd->callback([cmd, o] { runInfo(*cmd, *o); });
}

} // namespace vdbvox::cli
