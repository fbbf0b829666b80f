// render/accel/nanovdb_acceleration.h — what the NanoVDB view offers the
// per-frame acceleration: skip-grid occupancy from its own walker.
//
// Runs on: host.  One cellAt() per 8^3 cube, whole empty nodes and tiles
// marked in one go (walker_occupancy.h); cubes align to NanoVDB's absolute
// node grid.  The skip grid then feeds the start-depth map.  NanoVDB's leaves
// are walked as bricks by the view itself (views/nanovdb_view.h), so there is
// no frame data of its own.
#pragma once

#include "vdbvox/render/accel/view_acceleration.h"
#include "vdbvox/views/nanovdb_view.h"

namespace vdbvox {

template <>
struct ViewAcceleration<NanoVdbView> : NoViewAcceleration {
    static SkipGrid buildSkipGrid(const NanoVdbView& view, bool distances);
};

} // namespace vdbvox
