// scene_options.h — the flags that describe a procedural scene (a shape name
// with --param, repeated --shape layers, or --scene FILE, plus the default
// colouring), shared by `generate` and `animate`.  Runs on: host.
#pragma once

#include "vdbvox/procedural/scene_file.h"
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace vdbvox::cli {

struct SceneOptions {
    std::string shape;  ///< positional catalogue name
    std::string params; ///< --param for the positional shape
    std::vector<std::string> shapeSpecs;
    std::string sceneFile;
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

} // namespace vdbvox::cli
