// flag_rules.h — where each of a subcommand's flags applies and which values
// it takes, declared beside the option, checked for every run.
//
// Runs on: host, in the vdbvox executable only.  A flag given where it changes
// nothing is an error naming the flag and why (a user who types
// `convert a.vxd b.mxo --res 64` expects 64 voxels, and silence would hand them
// the input's own size); a value outside its range is an error naming the
// range.  Every option must have a rule: verifyFlagRules() runs before any
// command line is parsed and refuses to start a tool with an option that has
// none, so a new flag cannot be added without saying where it applies.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vdbvox {
enum class RenderMode : uint8_t; // render/render_settings.h
}

namespace vdbvox::cli {

/// Facts about a run that decide which flags apply.  Each command sets the
/// ones it knows; a rule applies when any of its facets is set (a rule
/// without facets always applies).
enum Facet : uint32_t {
    kMeshInput = 1u << 0,    ///< an input is a mesh (.obj .ply .off .stl) that is voxelized
    kVoxelInput = 1u << 1,   ///< an input is a voxel file
    kVdbInput = 1u << 2,     ///< an input is an OpenVDB file
    kMeshOutput = 1u << 3,   ///< the output is a mesh (.obj .ply)
    kVoxelOutput = 1u << 4,  ///< the output is a voxel file
    kSmoothOutput = 1u << 5, ///< the mesh output is an isosurface (--smooth)
    kVoxelRender = 1u << 6,  ///< voxels are ray-cast (not the Embree mesh baseline)
    kLitRender = 1u << 7,    ///< lights shade the image: --mode first, or accumulate with --shadows
    kFirstHit = 1u << 8,     ///< --mode first
    kAccumulate = 1u << 9,   ///< --mode accumulate
    kAimedCamera = 1u << 10, ///< the camera is aimed at a point (no --rotation)
    kProcedural = 1u << 11,  ///< the voxels come from procedural shapes or a scene file
    kNamedShape = 1u << 12,  ///< ... from one shape named on the command line
    kGif = 1u << 13,         ///< an animated GIF is written
};

/// One option's rule: where it applies, and the numbers it accepts.
struct FlagRule {
    std::string flag;    ///< "--res", or a positional's name
    uint32_t facets = 0; ///< 0: applies to every run of the command
    std::string where;   ///< completes "<flag> applies to ..."
    bool ranged = false;
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool minExclusive = false;
    std::string note; ///< what a special value means, e.g. "0 = all cores"

    /// Values lo..hi inclusive.
    FlagRule& range(double lo, double hi);
    /// Values >= lo (or > lo when `exclusive`).
    FlagRule& atLeast(double lo, bool exclusive = false);
    FlagRule& meaning(const std::string& specialValues);
};

/// The rules of one subcommand.
class FlagRules {
public:
    /// A flag for every run of the command (range checks still apply).
    FlagRule& always(const std::string& flag);
    /// A flag for runs with any of `facets`; `where` says which, for the error.
    FlagRule& when(const std::string& flag, uint32_t facets, const std::string& where);
    const FlagRule* find(const std::string& flag) const;

private:
    std::vector<FlagRule> mRules;
};

/// The rule table of `cmd`, created empty on first use.
FlagRules& flagRules(const CLI::App& cmd);

/// Throws std::logic_error naming every option of every subcommand of `app`
/// that has no rule.
void verifyFlagRules(const CLI::App& app);

/// Throws UsageError for the first flag given to `cmd` whose rule does not
/// apply under `facets` (`run` describes the run for the message, e.g.
/// "converting a voxel file to a voxel file"), then for the first value
/// outside its range.  Call first in every command's run.
void checkFlags(const CLI::App& cmd, uint32_t facets, const std::string& run);

/// Whether lights shade the image: first hits, and accumulated volumes with
/// shadows (kLitRender).
bool litRender(RenderMode mode, bool shadows);

/// The facets of a rendering with these settings (mode, shadows, rotation).
uint32_t renderFacets(const std::string& mode, bool shadows, bool rotation);

} // namespace vdbvox::cli
