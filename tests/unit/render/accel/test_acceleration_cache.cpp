// test_acceleration_cache.cpp — the acceleration kept between frames: later
// frames of one content reuse it and render the same image, an edited volume
// is rendered from its new content, views over a caller's buffer are never
// kept, and the store keeps to its bounds, least recently used out first.
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"

#include "vdbvox/render/accel/acceleration_cache.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/views/octree_view.h"
#include "vdbvox/volume/registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <typeinfo>
#include <variant>

using namespace vdbvox;
using vdbvox::test::mixedOctree;

namespace {

RenderSettings smallFrame(const Volume& v, double yaw)
{
    RenderSettings s;
    const WorldBox box = v.worldBounds();
    s.camera = autoFrameCamera(box, 160, 120, 40.0);
    // Turn the eye about the box's centre so that frames differ in camera only.
    const DVec3 centre = 0.5 * (box.lo + box.hi), d = s.camera.position() - centre;
    s.camera.lookAt(
        centre + DVec3(d.x * std::cos(yaw) - d.z * std::sin(yaw), d.y, d.x * std::sin(yaw) + d.z * std::cos(yaw)),
        centre);
    s.lights = {autoLight(box, s.camera)};
    s.threads = 2;
    return s;
}

RenderResult render(const Volume& v, const RenderSettings& s)
{
    return CpuRenderer().render(v.view(), v.transform(), s);
}

std::vector<Vec4> withoutAcceleration(const Volume& v, RenderSettings s)
{
    s.acceleration = false;
    return render(v, s).image.pixels();
}

class AccelerationCacheByBackend : public ::testing::TestWithParam<std::string> {};

} // namespace

TEST_P(AccelerationCacheByBackend, LaterFramesOfOneContentReuseItWithTheSameImage)
{
    const auto octree = mixedOctree(64);
    const auto v = convertVolume(*octree, BackendRegistry::global().require(GetParam()));
    AccelerationCache::process().clear();
    for (const double yaw : {0.0, 1.1, 2.6}) {
        const RenderSettings s = smallFrame(*v, yaw);
        const RenderResult first = render(*v, s);
        EXPECT_GT(first.brickBytes, 0u) << "the view has bricks or tables to keep";
        // Only the very first frame builds; a new camera still reuses.
        EXPECT_EQ(first.accelerationReused, yaw != 0.0);
        const RenderResult again = render(*v, s);
        EXPECT_TRUE(again.accelerationReused);
        ASSERT_EQ(again.image.pixels(), first.image.pixels());
        ASSERT_EQ(again.image.pixels(), withoutAcceleration(*v, s)) << "yaw " << yaw;
    }
    EXPECT_EQ(AccelerationCache::process().entries(), 1u);
}

TEST_P(AccelerationCacheByBackend, AnEditedVolumeIsRenderedFromItsNewContent)
{
    const auto octree = mixedOctree(64);
    const auto v = convertVolume(*octree, BackendRegistry::global().require(GetParam()));
    AccelerationCache::process().clear();
    const RenderSettings s = smallFrame(*v, 0.4);
    const std::vector<Vec4> before = render(*v, s).image.pixels();
    ASSERT_TRUE(render(*v, s).accelerationReused);
    // A slab through the middle, in front of and behind what was there, and
    // a hole where the solid block was.
    for (int z = 20; z < 44; ++z)
        for (int y = 10; y < 54; ++y) v->setVoxel(Coord(32, y, z), Rgba8(250, 20, 20, 255));
    for (int z = 8; z < 24; ++z)
        for (int y = 8; y < 24; ++y)
            for (int x = 8; x < 24; ++x) v->setVoxel(Coord(x, y, z), Rgba8());
    const RenderResult after = render(*v, s);
    EXPECT_FALSE(after.accelerationReused) << "an edit is a new content";
    EXPECT_NE(after.image.pixels(), before);
    ASSERT_EQ(after.image.pixels(), withoutAcceleration(*v, s));
    EXPECT_TRUE(render(*v, s).accelerationReused);
}

TEST(AccelerationCache, ViewsOverACallersBufferAreNeverKept)
{
    const auto v = mixedOctree(48);
    AccelerationCache::process().clear();
    OctreeView view = std::get<OctreeView>(v->view());
    ASSERT_NE(view.contentStamp, 0u) << "a volume's view carries its stamp";
    view.contentStamp = 0;
    const RenderSettings s = smallFrame(*v, 0.0);
    for (int i = 0; i < 2; ++i) EXPECT_FALSE(CpuRenderer().render(view, v->transform(), s).accelerationReused);
    EXPECT_EQ(AccelerationCache::process().entries(), 0u);
}

TEST(AccelerationCache, TwoVolumesOfTheSameShapeHaveTheirOwnEntries)
{
    const auto a = mixedOctree(48), b = mixedOctree(48);
    EXPECT_NE(std::get<OctreeView>(a->view()).contentStamp, std::get<OctreeView>(b->view()).contentStamp);
    AccelerationCache::process().clear();
    const RenderSettings s = smallFrame(*a, 0.0);
    EXPECT_FALSE(render(*a, s).accelerationReused);
    EXPECT_FALSE(render(*b, s).accelerationReused);
    EXPECT_EQ(AccelerationCache::process().entries(), 2u);
}

TEST_P(AccelerationCacheByBackend, ARetiredContentTakesItsEntryWithIt)
{
    AccelerationCache::process().clear();
    auto v = convertVolume(*mixedOctree(48), BackendRegistry::global().require(GetParam()));
    const RenderSettings s = smallFrame(*v, 0.0);
    render(*v, s);
    ASSERT_EQ(AccelerationCache::process().entries(), 1u);
    // An edit replaces the content: its old entry goes, the new one comes.
    v->setVoxel(Coord(1, 1, 1), Rgba8(9, 9, 9, 255));
    render(*v, s);
    EXPECT_EQ(AccelerationCache::process().entries(), 1u);
    EXPECT_TRUE(render(*v, s).accelerationReused);
    v.reset();
    EXPECT_EQ(AccelerationCache::process().entries(), 0u) << "a destroyed volume's entry stayed";
    EXPECT_EQ(AccelerationCache::process().bytes(), 0u);
}

TEST(AccelerationCache, KeepsItsBoundsLeastRecentlyUsedOutFirst)
{
    AccelerationCache cache;
    const auto key = [](uint64_t stamp) {
        return AccelerationCache::Key{std::type_index(typeid(int)), stamp, 0, false};
    };
    uint64_t size = 1;
    const auto get = [&](uint64_t stamp) {
        bool reused = false;
        const auto value = cache.obtain<uint64_t>(
            key(stamp), [&] { return std::make_shared<const uint64_t>(stamp); }, [&](const uint64_t&) { return size; },
            reused);
        EXPECT_EQ(*value, stamp) << "an entry is what was built under its key";
        return reused;
    };
    for (uint64_t k = 1; k <= AccelerationCache::kMaxEntries; ++k) EXPECT_FALSE(get(k));
    EXPECT_TRUE(get(1)); // 1 is now the most recently used; 2 the least
    EXPECT_FALSE(get(100));
    EXPECT_EQ(cache.entries(), AccelerationCache::kMaxEntries);
    EXPECT_TRUE(get(1));
    EXPECT_FALSE(get(2)) << "the least recently used entry went first";
    // The other parts of the key tell entries apart too.
    bool reused = true;
    cache.obtain<uint64_t>(
        AccelerationCache::Key{std::type_index(typeid(int)), 1, 0, true},
        [] { return std::make_shared<const uint64_t>(1); }, [](const uint64_t&) { return uint64_t(1); }, reused);
    EXPECT_FALSE(reused) << "a skip grid with distances is another entry";

    cache.clear();
    EXPECT_EQ(cache.entries(), 0u);
    // By bytes: an entry bigger than the whole capacity is used, not kept;
    // two that do not fit together leave one.
    size = AccelerationCache::kCapacityBytes + 1;
    EXPECT_FALSE(get(7));
    EXPECT_EQ(cache.entries(), 0u);
    size = AccelerationCache::kCapacityBytes / 2 + 1;
    EXPECT_FALSE(get(8));
    EXPECT_FALSE(get(9));
    EXPECT_EQ(cache.entries(), 1u);
    EXPECT_EQ(cache.bytes(), size);
    EXPECT_TRUE(get(9));
    EXPECT_FALSE(get(8));
}

INSTANTIATE_TEST_SUITE_P(Backends, AccelerationCacheByBackend, ::testing::Values("octree", "vdb", "dag"));
