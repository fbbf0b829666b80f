// test_light_clearance.cpp — a light's clearance never hides a voxel between
// the light and a point, and shadow rays that stop at it shade the same
// surface with far fewer steps.
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/render/accel/frame_acceleration.h"
#include "vdbvox/render/accel/light_clearance.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/render/render_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace vdbvox;
using vdbvox::test::makeVolume;
using vdbvox::test::mixedOctree;

namespace {

/// The lights of the cases below, in index space of a 128^3 volume: far,
/// near a corner of the bounds (the cone nearly 80 degrees wide), above.
const Vec3 kLights[] = {{300.0f, 180.0f, -150.0f}, {-40.0f, -30.0f, 150.0f}, {64.0f, 320.0f, 70.0f}};

/// A 64^3 torus and the acceleration of a small frame of it.
struct SmallTorusFrame {
    std::unique_ptr<Volume> volume = torus(64);
    FrameParams fp = frameOf(*volume);
    FrameAcceleration<OctreeView> accel{std::get<OctreeView>(volume->view()), fp.rays, fp.width, fp.height};

    static std::unique_ptr<Volume> torus(int res)
    {
        auto v = makeVolume("octree", res);
        generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
        return v;
    }
    static FrameParams frameOf(const Volume& v)
    {
        RenderSettings s;
        s.camera = Camera(32, 24, 40.0);
        return makeFrameParams(s, v.transform());
    }
};

} // namespace

// For points all over the volume (voxel corners, inside and outside the
// surface), the first voxel on the line from the light to the point lies
// beyond the point's clearance — StartDepthMap::kClearanceVoxels beyond,
// the cubes being grown by that much — in the coarse map of a light's first
// frame and the fine one of its next; and the clearance is most of the way
// for the torus, where most lines cross open space, the fine map's more.
TEST(LightClearance, NoVoxelLiesWithinALightsClearance)
{
    constexpr int res = 128;
    for (const bool scattered : {true, false}) {
        std::unique_ptr<Volume> v = scattered ? mixedOctree(res) : makeVolume("octree", res);
        if (!scattered) generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
        const OctreeView octree = std::get<OctreeView>(v->view());
        RenderSettings s;
        s.camera = Camera(64, 48, 40.0);
        const FrameParams fp = makeFrameParams(s, v->transform());
        const FrameAcceleration<OctreeView> accel(octree, fp.rays, fp.width, fp.height);
        std::uniform_int_distribution<int> pos(-4, res + 4);
        for (const Vec3& light : kLights) {
            double shareOf[2] = {0.0, 0.0};
            for (const LightClearanceMap::Detail level :
                 {LightClearanceMap::Detail::Coarse, LightClearanceMap::Detail::Fine}) {
                bool reused = false;
                const auto map = accel.lightClearance(light, reused);
                ASSERT_TRUE(map->enabled());
                ASSERT_FALSE(reused);
                ASSERT_EQ(map->detail(), level) << "coarse for the light's first frame, fine for its second";
                const LightClearanceView view = map->view();
                double clearShare = 0.0;
                int blocked = 0, tested = 0;
                std::mt19937 rng(5);
                for (int i = 0; i < 4000; ++i) {
                    const Vec3 p(float(pos(rng)), float(pos(rng)), float(pos(rng)));
                    const float clear = view.clearance(p);
                    Ray ray;
                    ray.origin = light;
                    const float distance = glm::length(p - light);
                    ray.dir = (p - light) / distance;
                    ray.tmax = distance;
                    detail::FirstHitVisitor hit;
                    octree.march(ray, hit);
                    ++tested;
                    if (hit.hit) {
                        ++blocked;
                        EXPECT_GE(hit.span.t0, clear + 0.9f * float(StartDepthMap::kClearanceVoxels))
                            << "light " << light.x << "," << light.y << "," << light.z << ", point " << p.x << ","
                            << p.y << "," << p.z << ": a voxel at " << hit.span.t0 << " inside the clearance " << clear;
                    }
                    clearShare += std::min(1.0, double(clear) / double(distance));
                }
                EXPECT_GT(blocked, 200) << "the lines must meet voxels for the test to mean anything";
                if (!scattered) {
                    EXPECT_GT(clearShare / tested, 0.6) << "the clearance must do its work";
                }
                shareOf[int(level)] = clearShare;
            }
            EXPECT_GT(shareOf[1], shareOf[0]) << "the fine map must come closer";
        }
    }
}

// A light inside the bounds' sphere gets no map (one camera cannot see all
// around it); the shadow rays then walk to it.
TEST(LightClearance, NoMapForALightAmongTheVoxels)
{
    const SmallTorusFrame frame;
    const FrameAcceleration<OctreeView>& accel = frame.accel;
    bool reused = false;
    EXPECT_FALSE(accel.lightClearance(Vec3(32.0f, 32.0f, 40.0f), reused)->enabled());
    EXPECT_TRUE(accel.lightClearance(Vec3(32.0f, 32.0f, 200.0f), reused)->enabled());
    EXPECT_FALSE(LightClearanceView().enabled());
    EXPECT_EQ(LightClearanceView().clearance(Vec3(1.0f)), 0.0f);
}

// A sun-like light, so far off that its boxes would grow by more than
// LightClearanceMap::kMaxGrowthVoxels for rounding, gets no map (its splats
// would be the rounding's footprints); one just inside the limit gets one.
// The camera's own start-depth map has a limit of its own, further out.
TEST(LightClearance, NoMapForALightTooFarForItsRounding)
{
    const SmallTorusFrame frame;
    const FrameAcceleration<OctreeView>& accel = frame.accel;
    const Vec3 lo(0.0f), hi(64.0f);
    // The distance along +y at which the growth reaches `growth` voxels.
    auto lightAt = [&](double growth) {
        return Vec3(32.0f, float((growth - StartDepthMap::kClearanceVoxels) / 1e-5), 32.0f);
    };
    const Vec3 near = lightAt(0.9 * LightClearanceMap::kMaxGrowthVoxels);
    const Vec3 far = lightAt(1.1 * LightClearanceMap::kMaxGrowthVoxels);
    ASSERT_LT(StartDepthMap::growthVoxels(near, lo, hi), LightClearanceMap::kMaxGrowthVoxels);
    ASSERT_GT(StartDepthMap::growthVoxels(far, lo, hi), LightClearanceMap::kMaxGrowthVoxels);
    bool reused = false;
    EXPECT_TRUE(accel.lightClearance(near, reused)->enabled());
    EXPECT_FALSE(accel.lightClearance(far, reused)->enabled());
    EXPECT_LT(LightClearanceMap::kMaxGrowthVoxels, StartDepthMap::kMaxGrowthVoxels);
    // A camera as far off keeps its map; one beyond its own limit does not.
    const SkipGridView grid = accel.skipGrid().view();
    RayGenerator rays = frame.fp.rays;
    rays.origin = far;
    EXPECT_TRUE(StartDepthMap::build(grid, lo, hi, rays, 32, 24).enabled());
    rays.origin = lightAt(1.1 * StartDepthMap::kMaxGrowthVoxels);
    EXPECT_FALSE(StartDepthMap::build(grid, lo, hi, rays, 32, 24).enabled());
}

// Every first hit of a frame shaded with its shadow rays stopping at the
// light's clearance, coarse and fine: the same colour as walking them to
// the light, bit for bit, in well under the steps (the fine map's fewer).
TEST(LightClearance, ShadowRaysStopShortAndShadeTheSame)
{
    constexpr int res = 128;
    std::unique_ptr<Volume> v = mixedOctree(res);
    generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
    const OctreeView plain = std::get<OctreeView>(v->view());
    for (const Vec3& light : kLights) {
        RenderSettings s;
        s.camera = Camera(96, 72, 45.0);
        s.camera.lookAt(DVec3(1.6, 2.2, 2.6), DVec3(0.0));
        s.shadows = true;
        PointLight world;
        world.position = Vec3(v->transform().indexToWorld(DVec3(light)));
        s.lights = {world};
        FrameParams fp = makeFrameParams(s, v->transform());
        const FrameAcceleration<OctreeView> accel(plain, fp.rays, fp.width, fp.height);
        const OctreeView& view = accel.view();
        fp.skip = accel.skipGrid().view();
        uint64_t stoppedBy[2] = {0, 0};
        for (const LightClearanceMap::Detail level :
             {LightClearanceMap::Detail::Coarse, LightClearanceMap::Detail::Fine}) {
            bool reused = false;
            const auto map = accel.lightClearance(fp.lights[0].position, reused);
            ASSERT_TRUE(map->enabled());
            ASSERT_EQ(map->detail(), level);
            const LightClearanceView clearance = map->view();
            FrameParams stopping = fp;
            stopping.lightClearance = &clearance;
            uint64_t walked = 0, stopped = 0;
            int hits = 0, shadowed = 0;
            for (int y = 0; y < fp.height; ++y)
                for (int x = 0; x < fp.width; ++x) {
                    const Ray ray = fp.rays.ray(x, y);
                    detail::FirstHitVisitor hit;
                    view.march(ray, hit);
                    if (!hit.hit) continue;
                    ++hits;
                    uint32_t a = 0, b = 0;
                    const Vec3 full = detail::shadeSurface(view, fp, ray, hit.span, nullptr, a);
                    const Vec3 shortened = detail::shadeSurface(view, stopping, ray, hit.span, nullptr, b);
                    EXPECT_EQ(full, shortened) << "pixel " << x << "," << y;
                    walked += a;
                    stopped += b;
                    fp.shadows = false;
                    if (detail::shadeSurface(view, fp, ray, hit.span, nullptr, a) != full) ++shadowed;
                    fp.shadows = true;
                }
            EXPECT_GT(hits, 1500);
            EXPECT_GT(shadowed, 50) << "some hits must be in shadow for the test to mean anything";
            EXPECT_LT(double(stopped), 0.8 * double(walked)) << "the clearance must save shadow steps";
            stoppedBy[int(level)] = stopped;
        }
        EXPECT_LT(stoppedBy[1], stoppedBy[0]) << "the fine map must save more";
    }
}

// A light that stays put keeps its map between frames of the same content
// (the AccelerationCache), a light that moves gets a new one, an edit drops
// it with the content; the images are those of frames without acceleration.
TEST(LightClearance, AStillLightsMapIsKeptBetweenFrames)
{
    auto v = makeVolume("octree", 64);
    generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
    RenderSettings s;
    s.camera = Camera(64, 48, 45.0);
    s.camera.lookAt(DVec3(1.6, 2.2, 2.6), DVec3(0.0));
    s.shadows = true;
    PointLight light;
    light.position = Vec3(2.5f, 3.0f, -1.0f);
    s.lights = {light};
    AccelerationCache::process().clear();
    const RenderResult first = CpuRenderer().render(v->view(), v->transform(), s);
    EXPECT_GT(first.lightClearanceBytes, 0u);
    EXPECT_FALSE(first.lightClearanceFine);
    EXPECT_EQ(AccelerationCache::process().entries(), 2u) << "the content's data and the light's coarse map";
    // The camera moves, the light stays: its second frame builds the fine
    // map, its third finds it.
    std::string where;
    for (const DVec3& eye : {DVec3(-1.8, 2.0, 2.4), DVec3(2.4, 1.0, -1.9)}) {
        s.camera.lookAt(eye, DVec3(0.0));
        const RenderResult again = CpuRenderer().render(v->view(), v->transform(), s);
        EXPECT_TRUE(again.lightClearanceFine);
        EXPECT_EQ(again.lightClearanceReused, eye.x > 0.0) << "built on the second frame, found on the third";
        EXPECT_GT(again.lightClearanceBytes, first.lightClearanceBytes);
        EXPECT_EQ(AccelerationCache::process().entries(), 2u) << "the fine map replaces the coarse one";
        RenderSettings plain = s;
        plain.acceleration = false;
        EXPECT_EQ(test::countDifferentPixels(again.image, CpuRenderer().render(v->view(), v->transform(), plain).image,
                                             &where),
                  0u)
            << where;
    }
    s.lights[0].position = Vec3(-2.5f, 3.0f, 1.0f);
    const RenderResult moved = CpuRenderer().render(v->view(), v->transform(), s);
    EXPECT_FALSE(moved.lightClearanceReused);
    EXPECT_FALSE(moved.lightClearanceFine);
    // As many still lights as a frame takes: their maps leave the content's
    // entry in the cache (a third frame finds everything).
    RenderSettings many = s;
    many.lights.clear();
    for (int l = 0; l < kMaxLights; ++l) {
        PointLight p = light;
        p.position = Vec3(2.5f - 0.6f * float(l), 3.3f, -1.0f + 0.3f * float(l)); // none where the light above is
        many.lights.push_back(p);
    }
    for (int frame = 0; frame < 3; ++frame) {
        const RenderResult r = CpuRenderer().render(v->view(), v->transform(), many);
        EXPECT_EQ(r.lightClearanceFine, frame > 0) << "frame " << frame;
        if (frame == 2) {
            EXPECT_TRUE(r.accelerationReused) << "the lights' maps pushed the content out";
            EXPECT_TRUE(r.lightClearanceReused);
        }
    }
    v->setVoxel(Coord(40, 40, 40), Rgba8(1, 2, 3, 255)); // a new content: a new map
    const RenderResult edited = CpuRenderer().render(v->view(), v->transform(), s);
    EXPECT_FALSE(edited.lightClearanceReused);
    RenderSettings plain = s;
    plain.acceleration = false;
    EXPECT_EQ(
        test::countDifferentPixels(edited.image, CpuRenderer().render(v->view(), v->transform(), plain).image, &where),
        0u)
        << where;
}
