// procedural/shape_spec.h — scenes from `--shape 'name:key=value,...'` flags.
//
// Runs on: host.
#pragma once

#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_node.h"

#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// Builds a scene from `--shape` specs "name:key=value,...", folded in order.
/// Besides the shape's parameters a spec takes op=union|intersection|difference,
/// color=r;g;b[;a], palette=NAME, by=x|y|z|height|radius|density, range=lo;hi.
/// Errors throw UsageError naming the spec.
std::shared_ptr<const SceneNode> parseShapeSpecs(const std::vector<std::string>& specs,
                                                 const Colouring& defaultColouring);

} // namespace vdbvox
