// views/volume_view.h — the closed set of render views, chosen once per frame.
//
// Runs on: host (std::variant); each alternative is itself a host/device view.
// Renderers std::visit this variant and instantiate the one kernel body per
// alternative.  A new backend adds its view header here (one line) and to its
// registry entry; nothing else in the renderers changes: the CUDA renderer
// uploads any view through its buffer, and a view without a
// ViewAcceleration specialisation (render/accel/view_acceleration.h) renders
// with its own walk alone.
//
// The view concept (trivially copyable; every method VDBVOX_HOSTDEV):
//   CoordBBox bounds() const;                          tight active bounds
//   Rgba8 value(const Coord&) const;                   one voxel
//   template <class V> uint32_t march(const Ray&, V&)  non-empty spans nearest
//                                                      first, returns the steps
//   const void* buffer() const; uint64_t bufferBytes() const;
//                                                      the one buffer it reads
//   View withBuffer(const void*) const;                the same view over a copy
#pragma once

#include "vdbvox/views/dag_view.h"
#include "vdbvox/views/dense_view.h"
#include "vdbvox/views/nanovdb_view.h"
#include "vdbvox/views/octree_view.h"

#include <type_traits>
#include <variant>

namespace vdbvox {

using VolumeView = std::variant<DenseView, OctreeView, NanoVdbView, DagView>;

static_assert(std::is_trivially_copyable_v<DenseView> && std::is_trivially_copyable_v<OctreeView> &&
                  std::is_trivially_copyable_v<NanoVdbView> && std::is_trivially_copyable_v<DagView>,
              "views are copied to kernels by value and uploaded byte for byte");

} // namespace vdbvox
