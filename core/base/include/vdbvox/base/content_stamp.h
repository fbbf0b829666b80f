// base/content_stamp.h — numbers that name one state of a structure's content
// for the life of the process.
//
// Runs on: host.  A volume takes a new stamp whenever its structure is
// replaced (a merge of edits, a load, a truncation) and its views carry it.
// Data derived from a view alone (the renderer's bricks, cube tables and skip
// grids, render/accel/acceleration_cache.h) can then be kept under the
// stamp and reused by later frames of the same content: an address may be
// reused by another tree once the first is freed, a stamp never is.  0 is
// never handed out; it marks a view that did not come from a volume (a view
// over a caller's buffer), whose derived data is never kept.
#pragma once

#include <cstdint>

namespace vdbvox {

/// A stamp no earlier call in this process returned (thread-safe; never 0).
uint64_t newContentStamp();

} // namespace vdbvox
