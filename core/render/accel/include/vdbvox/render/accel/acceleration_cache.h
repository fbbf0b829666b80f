// render/accel/acceleration_cache.h — the camera-independent acceleration
// of recently rendered view contents, kept between frames.
//
// Runs on: host.  What a frame derives from its view splits in two: the skip
// grid and the view's own data (the octree's bricks and cube table, the
// NanoVDB cube table, the DAG's brick grid and decoded top levels) depend on
// the content alone; the start-depth map depends on the camera.  The first
// part is kept here under the view's content stamp (base/content_stamp.h),
// so a turntable, a viewer, a Python loop or a benchmark's repetitions build
// it once per content, as a BVH is built once per mesh, and every later frame
// only splats its start depths.  A point light's clearance map depends on the
// content and the light alone, and is kept beside it the same way: a light
// that stays where it is while the camera moves (the viewer, a turntable
// with a fixed light) has its map built once — coarse for its first frame,
// fine for its second (frame_acceleration.h).  The table from the grid's
// bricks to their stored normals and bands (brick_normals.h) depends on the
// content and the normals, and is kept under both stamps.  A stamp names one content for the life of
// the process, so an entry can never describe another tree: an edited volume
// gets a new stamp, and a volume retires its old stamps as it replaces its
// content or is destroyed (retireContentStamp), which drops their entries.  Views with stamp 0 (over a
// caller's buffer) are never kept.  The cache holds at most kMaxEntries
// entries and kCapacityBytes bytes, least recently used first out; an entry
// is immutable and shared (std::shared_ptr), so a frame still holding one
// that was evicted renders on with it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <typeindex>
#include <vector>

namespace vdbvox {

class AccelerationCache {
public:
    /// Which derived data: the view's type, its content, its level of detail
    /// and whether the skip grid holds distances (orthographic frames); for a
    /// light's clearance map (light_clearance.h) also the light's position,
    /// bit for bit, and the map's detail (`light` false: the content's own
    /// data).
    struct Key {
        std::type_index view;
        uint64_t stamp;
        int32_t lodLevel;
        bool distances;
        bool light = false;
        float lightPosition[3] = {0.0f, 0.0f, 0.0f};
        uint8_t lightDetail = 0; ///< LightClearanceMap::Detail
        /// For what the renderer derives from stored normals as well as the
        /// content (brick_normals.h): the normals' stamp (NormalView::stamp).
        uint64_t normals = 0;
        bool operator==(const Key& o) const
        {
            return view == o.view && stamp == o.stamp && lodLevel == o.lodLevel && distances == o.distances &&
                   light == o.light && normals == o.normals &&
                   (!light || (lightPosition[0] == o.lightPosition[0] && lightPosition[1] == o.lightPosition[1] &&
                               lightPosition[2] == o.lightPosition[2] && lightDetail == o.lightDetail));
        }
    };
    /// A content's data, its bricks' normals and bands, and a clearance map
    /// for each of up to kMaxLights still lights, for two contents.
    static constexpr size_t kMaxEntries = 20;
    /// 128 MiB: a 512^3 model's entry is about 2.5 MB, the capped tables of
    /// the largest scenes about 30 MB.
    static constexpr uint64_t kCapacityBytes = uint64_t(128) << 20;

    /// The cache the CPU renderer uses.
    static AccelerationCache& process();

    /// The entry under `key`, or else build()'s result, kept when it fits.
    /// `bytes(value)` sizes an entry.  build() runs without the lock (two
    /// frames building the same key at once both build; one is kept).
    /// `reused` says whether the entry was found.
    template <class T>
    std::shared_ptr<const T> obtain(const Key& key, const std::function<std::shared_ptr<const T>()>& build,
                                    const std::function<uint64_t(const T&)>& bytes, bool& reused)
    {
        if (std::shared_ptr<const void> found = find(key)) {
            reused = true;
            return std::static_pointer_cast<const T>(found);
        }
        reused = false;
        std::shared_ptr<const T> made = build();
        keep(key, made, bytes(*made));
        return made;
    }

    /// The entry under `key`, or null.
    template <class T>
    std::shared_ptr<const T> lookUp(const Key& key)
    {
        return std::static_pointer_cast<const T>(find(key));
    }

    /// Drops the entry under `key`, if any (something built since supersedes it).
    void drop(const Key& key);
    /// Drops the entries of `stamp` (its content, or the normals, are gone).
    void forget(uint64_t stamp);

    size_t entries() const;
    uint64_t bytes() const;
    /// Drops every entry (frames holding one keep theirs).
    void clear();

private:
    struct Entry {
        Key key;
        std::shared_ptr<const void> value;
        uint64_t bytes;
        uint64_t lastUse;
    };
    std::shared_ptr<const void> find(const Key& key);
    void keep(const Key& key, std::shared_ptr<const void> value, uint64_t bytes);

    mutable std::mutex mMutex;
    std::vector<Entry> mEntries;
    uint64_t mBytes = 0;
    uint64_t mClock = 0;
};

} // namespace vdbvox
