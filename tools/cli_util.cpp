// cli_util.cpp — value parsing and shared output of the vdbvox tool (host).
#include "cli_util.h"
#include "flag_rules.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/system.h"
#include "vdbvox/base/memory_budget.h"
#include "vdbvox/mesh/mesh_io.h"

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <sstream>

namespace vdbvox::cli {

namespace {

std::vector<double> parseNumbers(const std::string& text, const std::string& what)
{
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || !std::isfinite(v))
            throw UsageError(what + ": '" + item + "' is not a number (in '" + text + "')");
        out.push_back(v);
    }
    return out;
}

} // namespace

DVec3 parseVec3(const std::string& text, const std::string& what)
{
    const auto v = parseNumbers(text, what);
    if (v.size() != 3) throw UsageError(what + ": expected x,y,z, got '" + text + "'");
    return DVec3(v[0], v[1], v[2]);
}

void parseImageSize(const std::string& text, int& width, int& height)
{
    const auto x = text.find_first_of("xX");
    long w = 0, h = 0;
    bool ok = x != std::string::npos;
    if (ok) {
        try {
            size_t u1 = 0, u2 = 0;
            const std::string a = text.substr(0, x), b = text.substr(x + 1);
            w = std::stol(a, &u1);
            h = std::stol(b, &u2);
            ok = u1 == a.size() && u2 == b.size();
        } catch (const std::exception&) {
            ok = false;
        }
    }
    if (!ok) throw UsageError("--size: expected WIDTHxHEIGHT, e.g. 1920x1080, got '" + text + "'");
    if (w < 1 || h < 1 || w > 32768 || h > 32768)
        throw UsageError("--size: width and height must be 1..32768, got '" + text + "'");
    width = int(w);
    height = int(h);
}

Rgba8 parseColour8(const std::string& text, const std::string& what)
{
    const auto v = parseNumbers(text, what);
    if (v.size() != 3 && v.size() != 4) throw UsageError(what + ": expected r,g,b or r,g,b,a, got '" + text + "'");
    for (double c : v)
        if (c < 0.0 || c > 255.0) throw UsageError(what + ": components must be 0..255, got '" + text + "'");
    return Rgba8(uint8_t(v[0]), uint8_t(v[1]), uint8_t(v[2]), uint8_t(v.size() == 4 ? v[3] : 255.0));
}

Vec4 parseColourF(const std::string& text, const std::string& what)
{
    const auto v = parseNumbers(text, what);
    if (v.size() != 3 && v.size() != 4) throw UsageError(what + ": expected r,g,b or r,g,b,a, got '" + text + "'");
    for (double c : v)
        if (c < 0.0 || c > 1.0) throw UsageError(what + ": components must be 0..1, got '" + text + "'");
    return Vec4(float(v[0]), float(v[1]), float(v[2]), float(v.size() == 4 ? v[3] : 1.0));
}

PointLight parseLight(const std::string& text)
{
    const auto v = parseNumbers(text, "--light");
    if (v.size() != 3 && v.size() != 6 && v.size() != 7 && v.size() != 8)
        throw UsageError("--light: expected x,y,z[,r,g,b[,intensity[,radius]]], got '" + text + "'");
    PointLight l;
    l.position = Vec3(float(v[0]), float(v[1]), float(v[2]));
    if (v.size() >= 6) {
        for (int i = 3; i < 6; ++i)
            if (v[i] < 0.0) throw UsageError("--light: colour components must be >= 0, got '" + text + "'");
        l.colour = Vec3(float(v[3]), float(v[4]), float(v[5]));
    }
    if (v.size() >= 7) {
        if (v[6] < 0.0) throw UsageError("--light: intensity must be >= 0, got '" + text + "'");
        l.intensity = float(v[6]);
    }
    if (v.size() == 8) l.radius = float(v[7]);
    return l;
}

const BackendEntry& chooseBackend(const std::string& flag, const std::string& path)
{
    const BackendRegistry& reg = BackendRegistry::global();
    if (!flag.empty()) return reg.require(flag);
    if (const BackendEntry* e = reg.byExtension(path)) return *e;
    std::string names;
    for (const auto& n : reg.names()) names += (names.empty() ? "" : ", ") + n;
    throw UsageError(path + ": cannot tell the backend from the extension; pass --backend (" + names + ")");
}

MemoryBudget memoryBudget(const std::string& text)
{
    MemoryBudget b = MemoryBudget::defaultBudget();
    if (!text.empty()) b.limitBytes = parseByteSize(text);
    MemoryBudget::setProcess(b); // the loaders check the same limit
    return b;
}

void addMemoryOption(CLI::App& cmd, std::string& target)
{
    // Parsed (and made the process budget) as soon as CLI11 reads it, so a
    // bad value fails before any work and the loaders see the limit.
    cmd.add_option_function<std::string>(
        "--max-memory",
        [&target](const std::string& v) {
            target = v;
            memoryBudget(v);
        },
        "refuse work whose estimated memory exceeds this (e.g. 8G; default: half of physical memory)");
    flagRules(cmd).always("--max-memory");
}

namespace {
const char* const kMeshInputFormats = ".obj .ply .off .stl .xyz .pts";
const char* const kMeshOutputFormats = ".obj .ply";

std::string voxelFormats()
{
    std::string s;
    for (const std::string& x : BackendRegistry::global().extensions()) s += (s.empty() ? "" : " ") + x;
    return s;
}
} // namespace

void requireInputFile(const std::string& path, bool meshes)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw FileError(path + ": no such file", FileError::Kind::NotFound);
    const std::string expected = "a voxel file (" + voxelFormats() + ")" +
                                 (meshes ? std::string(" or a mesh (") + kMeshInputFormats + ")" : std::string());
    if (std::filesystem::is_directory(path, ec)) throw FileError(path + ": is a folder, expected " + expected);
    if (meshes && isMeshFile(path)) return;
    if (!BackendRegistry::global().forFile(path))
        throw Error(path + ": not a format vdbvox reads, expected " + expected);
}

void requireOutputFile(const std::string& path)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw Error(path + ": is a folder; name a file in it, whose extension picks the format: a voxel file (" +
                    voxelFormats() + ") or a mesh (" + kMeshOutputFormats + ")");
    checkWritable(path);
}

Transform unitCubeTransform(const Transform& xform, const WorldBox& box)
{
    const DVec3 centre = (box.lo + box.hi) * 0.5;
    const DVec3 size = box.hi - box.lo;
    const double half = std::max(0.5 * std::max({size.x, size.y, size.z}), 1e-300);
    return Transform(xform.voxelSize() / half, (xform.origin() - centre) / half);
}

uint32_t inputFacets(const std::string& path)
{
    if (isMeshFile(path)) return kMeshInput;
    return kVoxelInput | (lowerExtension(path) == ".vdb" ? kVdbInput : 0u);
}

std::string describeInput(const std::string& path)
{
    return (isMeshFile(path)                 ? "a mesh ("
            : lowerExtension(path) == ".vdb" ? "an OpenVDB file ("
                                             : "a voxel file (") +
           path + ")";
}

struct ThreadLimit::Control {
    tbb::global_control control;
    explicit Control(int threads) : control(tbb::global_control::max_allowed_parallelism, size_t(threads)) {}
};

ThreadLimit::ThreadLimit(int threads)
{
    if (threads > 0) mControl = std::make_unique<Control>(threads);
}

ThreadLimit::~ThreadLimit() = default;

void addInputOptions(CLI::App& cmd, OpenOptions& target)
{
    cmd.add_option("--grid", target.gridName,
                   ".vdb input: the grid to read, by name or as #N (default: vdbvox's density and Cd grids, else the "
                   "first float grid; a fog takes its colours from a Cd grid beside it)");
    cmd.add_flag("--levelset-interior", target.levelSetInterior,
                 ".vdb level sets: fill the inside (default: only voxels on the surface)");
    cmd.add_option("--density-scale", target.densityScale,
                   ".vdb fog volumes: alpha = density x this (default: 1, or 1 / the largest density when densities "
                   "exceed 1, so none saturates; every voxel with density > 0 is kept)")
        ->check(CLI::PositiveNumber);
    FlagRules& rules = flagRules(cmd);
    for (const char* flag : {"--grid", "--levelset-interior"}) rules.when(flag, kVdbInput, ".vdb input");
    rules.when("--density-scale", kVdbInput, ".vdb input").atLeast(0.0, true);
}

void addNoClobberOption(CLI::App& cmd, bool& target)
{
    cmd.add_flag("--no-clobber", target, "refuse to replace output files that already exist");
    flagRules(cmd).always("--no-clobber");
}

void refuseToClobber(bool noClobber, const std::string& path)
{
    std::error_code ec;
    if (noClobber && !path.empty() && std::filesystem::exists(path, ec))
        throw Error(path + ": already exists, and --no-clobber refuses to replace it");
}

void printStatistics(const std::string& heading, const Statistics& stats)
{
    size_t width = 0;
    for (const auto& e : stats.entries()) width = std::max(width, e.key.size());
    std::printf("%s\n", heading.c_str());
    for (const auto& e : stats.entries())
        std::printf("  %-*s  %s\n", int(width), e.key.c_str(), formatStatistic(e).c_str());
}

nlohmann::json toJson(const Statistics& stats)
{
    nlohmann::json j = nlohmann::json::object();
    for (const auto& e : stats.entries()) std::visit([&](const auto& v) { j[e.key] = v; }, e.value);
    return j;
}

nlohmann::json machineJson()
{
    return {{"cpu", cpuModelName()},
            {"hardware_threads", hardwareThreads()},
            {"physical_memory_bytes", physicalMemoryBytes()},
            {"peak_rss_bytes", peakResidentBytes()}}; // so far: the JSON is written at the end of the work
}

void writeJsonFile(const std::string& path, const nlohmann::json& j)
{
    const std::string text = j.dump(2) + "\n";
    AtomicFileWriter out(path);
    out.write(text.data(), text.size());
    out.commit();
}

} // namespace vdbvox::cli
