// render/accel/frame_acceleration.h — everything a frame derives from its
// view before the first ray, in one object.
//
// Runs on: host.  FrameAcceleration<View> gives one frame the skip grid, the
// view's own data (ViewAcceleration<View>::build, attached to a copy of the
// view) and the start-depth map.  The first two depend on the content alone
// and come from the process's AccelerationCache when the view's content was
// rendered before (built and kept otherwise); the map depends on the camera
// and is splatted for every frame.  Its view() is the view to render: the
// caller's view with the data attached.  For a view without a
// ViewAcceleration specialisation all of it is empty and the frame walks the
// structure alone.  This header is also the one list of the views that opt
// in: add a specialisation's header below.
#pragma once

#include "vdbvox/base/ray.h"
#include "vdbvox/base/ray_generator.h"
#include "vdbvox/render/accel/acceleration_cache.h"
#include "vdbvox/render/accel/brick_normals.h"
#include "vdbvox/render/accel/dag_acceleration.h"
#include "vdbvox/render/accel/light_clearance.h"
#include "vdbvox/render/accel/nanovdb_acceleration.h"
#include "vdbvox/render/accel/octree_acceleration.h"
#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/render/accel/view_acceleration.h"
#include "vdbvox/views/volume_view.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <typeinfo>
#include <variant>

namespace vdbvox {

template <class View>
class FrameAcceleration {
public:
    using Traits = ViewAcceleration<View>;

    /// Builds the acceleration of `view` for primary rays from `rays` over a
    /// width x height image.  Frames start their rays from the start-depth
    /// map, which needs only occupancy; an orthographic frame's skip grid
    /// also keeps distances, for the rays the map does not start (those
    /// from before the bounds: marchStart's jumps) and for a frame without
    /// a map (render_kernel.h, tileMarchStart).
    FrameAcceleration(const View& view, const RayGenerator& rays, int width, int height)
        : mStarted(std::chrono::steady_clock::now()), mView(view), mDistances(rays.orthographic != 0),
          mContent(obtainContent(view, mDistances, mReused))
    {
        Traits::attach(mView, mContent->data);
        const CoordBBox bounds = view.bounds();
        if (!bounds.empty()) {
            Vec3 lo, hi;
            indexBoxCorners(bounds, lo, hi);
            const SkipGridView grid = mContent->skip.view();
            const std::unique_ptr<CubeRefinement> refinement = Traits::refinement(mView, grid);
            mStarts = StartDepthMap::build(grid, lo, hi, rays, width, height, refinement.get());
        }
        mMilliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - mStarted).count();
    }
    FrameAcceleration(const FrameAcceleration&) = delete;
    FrameAcceleration& operator=(const FrameAcceleration&) = delete;

    /// The view to render: the caller's, with the content data attached.
    const View& view() const { return mView; }
    const SkipGrid& skipGrid() const { return mContent->skip; }
    const StartDepthMap& startDepths() const { return mStarts; }
    /// The clearance map of a point light at `light` (index space) over this
    /// frame's occupancy, for its shadow rays; disabled where the view has
    /// no skip grid or the light is inside the bounds' sphere.  Kept in the
    /// AccelerationCache beside the content's data (for views with a stamp):
    /// a light's first frame builds the coarse map, the next frame with the
    /// light where it was builds the fine one, which later frames find —
    /// a light that moves every frame (the auto light of a turntable) pays
    /// for coarse maps only, a still one for a fine map once.  `reused` says
    /// whether the map was found in the cache.
    std::shared_ptr<const LightClearanceMap> lightClearance(const Vec3& light, bool& reused) const
    {
        using Detail = LightClearanceMap::Detail;
        reused = false;
        const auto build = [&](Detail detail) {
            auto map = std::make_shared<LightClearanceMap>();
            const CoordBBox bounds = mView.bounds();
            const SkipGridView grid = mContent->skip.view();
            if (bounds.empty() || !grid.enabled()) return std::shared_ptr<const LightClearanceMap>(map);
            Vec3 lo, hi;
            indexBoxCorners(bounds, lo, hi);
            const std::unique_ptr<CubeRefinement> refinement = Traits::refinement(mView, grid);
            *map = LightClearanceMap::build(grid, lo, hi, light, refinement.get(), detail);
            return std::shared_ptr<const LightClearanceMap>(map);
        };
        const uint64_t stamp = Traits::contentStamp(mView);
        if (stamp == 0) return build(Detail::Coarse);
        AccelerationCache& cache = AccelerationCache::process();
        AccelerationCache::Key key{std::type_index(typeid(View)), stamp, Traits::lodLevel(mView), mDistances};
        key.light = true;
        for (int a = 0; a < 3; ++a) key.lightPosition[a] = light[a];
        const auto bytes = [](const LightClearanceMap& m) { return uint64_t(m.bytes()); };
        key.lightDetail = uint8_t(Detail::Fine);
        if (auto fine = cache.lookUp<LightClearanceMap>(key)) {
            reused = true;
            return fine;
        }
        key.lightDetail = uint8_t(Detail::Coarse);
        const AccelerationCache::Key coarseKey = key;
        const bool seen = cache.lookUp<LightClearanceMap>(coarseKey) != nullptr;
        const Detail detail = seen ? Detail::Fine : Detail::Coarse;
        key.lightDetail = uint8_t(detail);
        auto map = cache.obtain<LightClearanceMap>(
            key, [&] { return build(detail); }, bytes, reused);
        // The fine map supersedes the coarse one: a light keeps one entry,
        // and a scene of many still lights does not push its content out.
        if (detail == Detail::Fine) cache.drop(coarseKey);
        return map;
    }
    /// The table from the view's grid bricks to `normals` and their bands
    /// (brick_normals.h), kept in the AccelerationCache under the content's
    /// and the normals' stamps: built once for a content and its normals
    /// (0.6-0.9 ms on the bunny at 512^3, 2 threads, before any ray), found by
    /// every later frame.  Empty for a view without a brick grid or without
    /// normals.
    std::shared_ptr<const BrickNormals> brickNormals(const NormalView& normals) const
    {
        const auto build = [&] {
            auto table = std::make_shared<BrickNormals>();
            if constexpr (HasBrickGrid<View>::value) {
                if (normals.enabled() && mView.walksBricks()) *table = BrickNormals::build(mView.brickGrid(), normals);
            }
            return std::shared_ptr<const BrickNormals>(table);
        };
        const uint64_t stamp = Traits::contentStamp(mView);
        if (stamp == 0 || normals.stamp == 0) return build();
        AccelerationCache::Key key{std::type_index(typeid(View)), stamp, Traits::lodLevel(mView), mDistances};
        key.normals = normals.stamp;
        bool reused = false;
        return AccelerationCache::process().obtain<BrickNormals>(
            key, build, [](const BrickNormals& t) { return uint64_t(t.bytes()); }, reused);
    }
    /// Bytes of the view's own data (the octree's bricks and cube table).
    uint64_t contentDataBytes() const { return mContent->data.bytes(); }
    /// Whether the skip grid and the view's data came from the cache.
    bool reused() const { return mReused; }
    /// How long building (or finding) all of it took.
    double milliseconds() const { return mMilliseconds; }

private:
    /// What the frame shares with every other frame of the same content.
    struct Content {
        SkipGrid skip;
        typename Traits::ContentData data;
        uint64_t bytes() const { return skip.bytes() + data.bytes(); }
    };

    static std::shared_ptr<const Content> obtainContent(const View& view, bool distances, bool& reused)
    {
        const auto build = [&] {
            // The view's data first: the skip grid's occupancy walk may use it
            // (the DAG's decoded top levels), instead of deriving it again.
            typename Traits::ContentData data = Traits::build(view);
            View attached = view;
            Traits::attach(attached, data);
            SkipGrid skip = Traits::buildSkipGrid(attached, distances);
            return std::shared_ptr<const Content>(new Content{std::move(skip), std::move(data)});
        };
        const uint64_t stamp = Traits::contentStamp(view);
        reused = false;
        if (stamp == 0) return build();
        const AccelerationCache::Key key{std::type_index(typeid(View)), stamp, Traits::lodLevel(view), distances};
        return AccelerationCache::process().obtain<Content>(
            key, build, [](const Content& c) { return c.bytes(); }, reused);
    }

    std::chrono::steady_clock::time_point mStarted;
    View mView;
    bool mDistances = false; ///< the skip grid holds distances (an orthographic frame)
    bool mReused = false;
    std::shared_ptr<const Content> mContent;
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
