// views/volume_view.h — the closed set of render views, chosen once per frame.
//
// Runs on: host (std::variant); each alternative is itself a host/device view.
// Renderers std::visit this variant and instantiate the one kernel body per
// alternative.  A new backend adds its view header here (one line) and to its
// registry entry; nothing else in the renderers changes.
#pragma once

#include "vdbvox/views/dense_view.h"
#include "vdbvox/views/nanovdb_view.h"
#include "vdbvox/views/octree_view.h"

#include <variant>

namespace vdbvox {

using VolumeView = std::variant<DenseView, OctreeView, NanoVdbView>;

} // namespace vdbvox
