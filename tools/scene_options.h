// scene_options.h — the flags that describe a procedural scene (a shape name
// with --param, repeated --shape layers, or --scene FILE, plus the default
// colouring), shared by `generate`, `animate` and the Python module's
// generate(), and the generation itself.  Runs on: host.
#pragma once

#include "vdbvox/base/memory_budget.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/volume/registry.h"
#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

namespace vdbvox::cli {

struct SceneOptions {
    std::string shape;  ///< positional catalogue name
    std::string params; ///< --param for the positional shape
    std::vector<std::string> shapeSpecs;
    std::string sceneFile;
    std::string sceneText; ///< a JSON scene given as text (the Python module's dict scenes)
    std::string colour = "230,140,60";
    std::string palette;
    std::string paletteBy;
    /// A short name for messages and reports.
    std::string label() const;
};

/// Registers the scene flags; `positional` also adds the shape-name argument.
void addSceneOptions(CLI::App& cmd, SceneOptions& o, bool positional);
/// Builds the scene the flags describe (exactly one source must be given).
Scene buildScene(const SceneOptions& o);

/// The resolution a generation runs at: `res` when given (>= 1), else the
/// scene file's, else 256; checked against 1..65536.
int sceneResolution(const Scene& scene, int res, const std::string& label);

/// `scene` voxelized at res^3 over world [-1,1]^3 into the storage backend
/// of `backend`, as `generate` does: the staging and (dense) volume checked
/// against `budget` first, the sparse volume after every chunk.  Errors start
/// with `label` (the output file, for the CLI) and end in "nothing was
/// written"; a scene that covers no voxel is an error.  generate_ms and
/// voxels_evaluated go to `stages`.
std::unique_ptr<Volume> generateScene(const Scene& scene, const std::string& sceneLabel, int res,
                                      const BackendEntry& backend, int threads, const MemoryBudget& budget,
                                      const std::string& label, Statistics& stages);

} // namespace vdbvox::cli
