// cli_util.h — parsing of the tool's value syntaxes and its shared output steps.
//
// Runs on: host, in the vdbvox executable only.
#pragma once

#include "vdbvox/render/light.h"
#include "vdbvox/base/math.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/base/memory_budget.h"
#include "vdbvox/base/voxel.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {
class Image;
}

namespace vdbvox::cli {

/// "x,y,z" -> vector; `what` names the flag in the error.
DVec3 parseVec3(const std::string& text, const std::string& what);
/// "WxH" -> width, height (each 1..32768).
void parseImageSize(const std::string& text, int& width, int& height);
/// "r,g,b[,a]" with components 0..255.
Rgba8 parseColour8(const std::string& text, const std::string& what);
/// "r,g,b[,a]" with components 0..1 (linear).
Vec4 parseColourF(const std::string& text, const std::string& what);
/// "x,y,z[,r,g,b[,intensity[,radius]]]" (colour 0..1).
PointLight parseLight(const std::string& text);

/// The backend named by --backend, else the one the file extension implies.
const BackendEntry& chooseBackend(const std::string& flag, const std::string& path);
/// --max-memory text ("" = default budget).
MemoryBudget memoryBudget(const std::string& text);

/// Prints statistics as aligned "key: value" lines under a heading.
void printStatistics(const std::string& heading, const Statistics& stats);
nlohmann::json toJson(const Statistics& stats);
/// Machine description for reports: CPU model, hardware threads.
nlohmann::json machineJson();
/// Writes JSON atomically (temp file + rename).
void writeJsonFile(const std::string& path, const nlohmann::json& j);

/// Adds --grid and --levelset-interior (how foreign .vdb files are read).
void addInputOptions(CLI::App& cmd, OpenOptions& target);

/// Adds --no-clobber: refuse to replace existing output files.
void addNoClobberOption(CLI::App& cmd, bool& target);
/// Throws vdbvox::Error when `noClobber` is set and `path` exists (checked
/// before any work starts; outputs are still written atomically).
void refuseToClobber(bool noClobber, const std::string& path);

/// Adds the --max-memory option shared by every command that allocates.
void addMemoryOption(CLI::App& cmd, std::string& target);

/// An input file a command reads: it exists, is not a folder, and is a voxel
/// file some backend reads or (with `meshes`) a mesh; the error lists what
/// would be.
void requireInputFile(const std::string& path, bool meshes = true);
/// An output file name a command writes: in an existing folder and not a
/// folder itself; the error lists the extensions that pick the format.
void requireOutputFile(const std::string& path);

/// The cube around `box` (its centre, its longest side) mapped onto world
/// [-1,1]^3: `xform` moved and scaled so that a volume there fills it.
Transform unitCubeTransform(const Transform& xform, const WorldBox& box);

/// The flag facets (flag_rules.h) of an input file: a mesh, a voxel file, a .vdb.
uint32_t inputFacets(const std::string& path);
/// "a mesh (bunny.obj)", "a voxel file (a.vxd)": the input, for messages.
std::string describeInput(const std::string& path);

/// Caps the worker threads of everything the command runs (TBB), for as
/// long as the value lives; 0 leaves every core.
class ThreadLimit {
public:
    explicit ThreadLimit(int threads);
    ~ThreadLimit();
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;

private:
    struct Control;
    std::unique_ptr<Control> mControl;
};

} // namespace vdbvox::cli
