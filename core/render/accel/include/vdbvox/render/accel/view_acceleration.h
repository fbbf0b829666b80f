// render/accel/view_acceleration.h — the customisation point through which a
// render view offers acceleration.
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
//   struct ContentData { uint64_t bytes() const; };  what it derives from the
//                                                  view's content alone
//                                                  (bricks, tables), kept
//                                                  between frames
//   static ContentData build(const View& view);
//   static SkipGrid buildSkipGrid(const View&, bool distances);
//                                                  (given the view with its
//                                                  ContentData attached)
//   static void attach(View& view, const ContentData& data);
//                                                  points `view` at `data`
//   static std::unique_ptr<CubeRefinement> refinement(const View&,
//                                                     const SkipGridView&);
//                                                  what the (attached) view
//                                                  knows inside the grid's
//                                                  cubes, or null
//   static uint64_t contentStamp(const View&);     the view's stamp (0: keep
//   static int32_t lodLevel(const View&);          nothing) and level of detail,
//                                                  which key the kept data
//                                                  (acceleration_cache.h)
#pragma once

#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/render/accel/start_depth.h"

#include <cstdint>
#include <memory>

namespace vdbvox {

/// The answers of a view that offers no acceleration (the dense baseline,
/// whose only empty-space skipping is the clip to its active bounds).
/// Specialisations may derive from it and replace what they offer.
struct NoViewAcceleration {
    struct ContentData {
        uint64_t bytes() const { return 0; }
    };
    template <class View>
    static SkipGrid buildSkipGrid(const View&, bool /*distances*/)
    {
        return SkipGrid();
    }
    template <class View>
    static ContentData build(const View&)
    {
        return ContentData();
    }
    template <class View>
    static void attach(View&, const ContentData&)
    {}
    template <class View>
    static std::unique_ptr<CubeRefinement> refinement(const View&, const SkipGridView&)
    {
        return nullptr;
    }
    template <class View>
    static uint64_t contentStamp(const View&)
    {
        return 0;
    }
    template <class View>
    static int32_t lodLevel(const View&)
    {
        return 0;
    }
};

/// Primary template: no acceleration.  Specialised per view type.
template <class View>
struct ViewAcceleration : NoViewAcceleration {};

} // namespace vdbvox
