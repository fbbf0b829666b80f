// render/accel/view_acceleration.h — the customisation point through which a
// render view offers per-frame acceleration.
//
// Runs on: host.  The CPU renderer derives, before each frame, data that
// makes its walks cheaper without changing a single pixel: the empty-space
// skip grid, the start-depth map splatted from it, and whatever the view adds
// of its own (the octree's occupancy bricks and cube table).  What a view
// offers is said by a specialisation of ViewAcceleration<View>; the primary
// template offers nothing, so a new view renders correctly — with its own
// walk alone — before anyone writes a line here.  To opt in, specialise it
// (as octree_acceleration.h and nanovdb_acceleration.h do) and include the
// specialisation in frame_acceleration.h.
//
// A specialisation provides:
//   struct FrameData { uint64_t bytes() const; };  what it builds per frame, owned
//                                                  for the frame (bricks, tables)
//   static SkipGrid buildSkipGrid(const View&, bool distances);
//   static FrameData attach(View& view);           builds FrameData and points
//                                                  `view` at it
//   static const CubeRefinement* refinement(FrameData&, const View&,
//                                           const SkipGridView&);
//                                                  what the view knows inside
//                                                  the grid's cubes (or null;
//                                                  kept in FrameData)
#pragma once

#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/render/accel/start_depth.h"

#include <cstdint>

namespace vdbvox {

/// The answers of a view that offers no acceleration (the dense baseline,
/// whose only empty-space skipping is the clip to its active bounds).
/// Specialisations may derive from it and replace what they offer.
struct NoViewAcceleration {
    struct FrameData {
        uint64_t bytes() const { return 0; }
    };
    template <class View>
    static SkipGrid buildSkipGrid(const View&, bool /*distances*/)
    {
        return SkipGrid();
    }
    template <class View>
    static FrameData attach(View&)
    {
        return FrameData();
    }
    template <class View>
    static const CubeRefinement* refinement(FrameData&, const View&, const SkipGridView&)
    {
        return nullptr;
    }
};

/// Primary template: no acceleration.  Specialised per view type.
template <class View>
struct ViewAcceleration : NoViewAcceleration {};

} // namespace vdbvox
