// base/content_stamp.h — numbers that name one state of a structure's content
// for the life of the process.
//
// Runs on: host.  A volume takes a new stamp whenever its structure is
// replaced (a merge of edits, a load, a truncation) and its views carry it.
// Data derived from a view alone (the renderer's bricks, cube tables and skip
// grids, render/accel/acceleration_cache.h) can then be kept under the
// stamp and reused by later frames of the same content: an address may be
// reused by another tree once the first is freed, a stamp never is; and a
// volume retires its stamps (retireContentStamp) as it replaces its content
// or is destroyed, so what is kept under them goes with them.  0 is
// never handed out; it marks a view that did not come from a volume (a view
// over a caller's buffer), whose derived data is never kept.
#pragma once

#include <cstdint>

namespace vdbvox {

/// A stamp no earlier call in this process returned (thread-safe; never 0).
uint64_t newContentStamp();

/// Says that no view will carry `stamp` again — its content was replaced or
/// its volume destroyed — so data kept under it can go now instead of when
/// it ages out.  Calls the hook set below, if any; 0 is ignored.
void retireContentStamp(uint64_t stamp);

/// The one function retireContentStamp() calls (the render acceleration
/// cache sets it when it is first used; base cannot call up into render).
void setContentRetiredHook(void (*hook)(uint64_t stamp));

} // namespace vdbvox
