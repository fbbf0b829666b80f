// procedural/scene_file.h — JSON scene files (docs/FORMATS.md, "Scene files").
//
// Runs on: host.  Parsing is single-threaded; the scene it returns is
// immutable.  nlohmann-json stays in scene_file.cpp.
#pragma once

#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_node.h"

#include <memory>
#include <string>

namespace vdbvox {

/// A parsed scene and the settings its file may carry.
struct Scene {
    std::shared_ptr<const SceneNode> root;
    int resolution = 0; ///< 0 = not given by the file
};

/// Reads a JSON scene file.  Syntax and meaning errors throw vdbvox::Error
/// naming the file, line and column ("scene.json:4:17: ...").
Scene loadSceneFile(const std::string& path, const Colouring& defaultColouring);
/// The same from text; `name` is used in messages (the fuzz target's entry point).
Scene parseSceneText(const std::string& text, const std::string& name, const Colouring& defaultColouring);

} // namespace vdbvox
