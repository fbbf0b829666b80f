// render/accel/frame_acceleration.h — everything a frame derives from its
// view before the first ray, in one object.
//
// Runs on: host.  FrameAcceleration<View> builds, for one frame, the skip
// grid, the view's own frame data (ViewAcceleration<View>::attach) and the
// start-depth map, in that order, and owns them until the frame is done.  Its
// view() is the view to render: the caller's view with the frame data
// attached.  For a view without a ViewAcceleration specialisation all of it
// is empty and the frame walks the structure alone.  This header is also the
// one list of the views that opt in: add a specialisation's header below.
#pragma once

#include "vdbvox/base/ray.h"
#include "vdbvox/base/ray_generator.h"
#include "vdbvox/render/accel/dag_acceleration.h"
#include "vdbvox/render/accel/nanovdb_acceleration.h"
#include "vdbvox/render/accel/octree_acceleration.h"
#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/render/accel/view_acceleration.h"
#include "vdbvox/views/volume_view.h"

#include <chrono>
#include <cstdint>
#include <variant>

namespace vdbvox {

template <class View>
class FrameAcceleration {
public:
    using Traits = ViewAcceleration<View>;

    /// Builds the acceleration of `view` for primary rays from `rays` over a
    /// width x height image.  A perspective frame starts its rays from the
    /// start-depth map, which needs only occupancy; an orthographic one jumps
    /// by the skip grid's distances (render_kernel.h, tileMarchStart).
    FrameAcceleration(const View& view, const RayGenerator& rays, int width, int height)
        : mStarted(std::chrono::steady_clock::now()), mView(view),
          mSkip(Traits::buildSkipGrid(view, /*distances=*/rays.orthographic != 0)), mData(Traits::attach(mView))
    {
        const CoordBBox bounds = view.bounds();
        if (!bounds.empty()) {
            Vec3 lo, hi;
            indexBoxCorners(bounds, lo, hi);
            const SkipGridView grid = mSkip.view();
            mStarts = StartDepthMap::build(grid, lo, hi, rays, width, height, Traits::refinement(mData, mView, grid));
        }
        mMilliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - mStarted).count();
    }
    FrameAcceleration(const FrameAcceleration&) = delete;
    FrameAcceleration& operator=(const FrameAcceleration&) = delete;

    /// The view to render: the caller's, with the frame data attached.
    const View& view() const { return mView; }
    const SkipGrid& skipGrid() const { return mSkip; }
    const StartDepthMap& startDepths() const { return mStarts; }
    /// Bytes of the view's own frame data (the octree's bricks and cube table).
    uint64_t frameDataBytes() const { return mData.bytes(); }
    /// How long building all of it took.
    double milliseconds() const { return mMilliseconds; }

private:
    std::chrono::steady_clock::time_point mStarted;
    View mView;
    SkipGrid mSkip;
    typename Traits::FrameData mData;
    StartDepthMap mStarts;
    double mMilliseconds = 0.0;
};

/// The skip grid a view offers (disabled for views without acceleration).
inline SkipGrid buildSkipGrid(const VolumeView& view, bool distances = true)
{
    return std::visit(
        [&](const auto& v) { return ViewAcceleration<std::decay_t<decltype(v)>>::buildSkipGrid(v, distances); }, view);
}

} // namespace vdbvox
