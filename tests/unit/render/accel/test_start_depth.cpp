// test_start_depth.cpp — the start-depth map never starts a ray past its
// first voxel, and does its work.
#include "test_util.h"
#include "unit/render/accel/accel_fixtures.h"

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/render/accel/frame_acceleration.h"
#include "vdbvox/render/accel/octree_acceleration.h"
#include "vdbvox/render/accel/skip_grid.h"
#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/render/render_kernel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <random>

using namespace vdbvox;
using vdbvox::test::AcceleratedOctree;
using vdbvox::test::makeVolume;
using vdbvox::test::mixedOctree;

namespace {

/// What a start-depth map of an octree is built from: its skip grid, the
/// corners of its active box, the view with its bricks attached and their
/// refinement.  (Built in place; the refinement refers to the view.)
struct SplatSource {
    explicit SplatSource(const Volume& v)
        : octree(std::get<OctreeView>(v.view())), grid(buildSkipGrid(octree)), accelerated(octree),
          bricks(accelerated.view)
    {
        indexBoxCorners(octree.bounds(), lo, hi);
    }
    OctreeView octree;
    SkipGrid grid;
    AcceleratedOctree accelerated;
    OctreeBrickRefinement bricks;
    Vec3 lo, hi;
};

} // namespace

// A brick whose voxels lie far apart is splatted by its octants: a pixel
// that sees only the far voxel starts its ray near that voxel, not at the
// brick's nearest one (and still before it).
TEST(StartDepthMap, ABricksFarOctantStartsItsOwnRays)
{
    constexpr int res = 64;
    std::unique_ptr<Volume> v = makeVolume("octree", res);
    const Coord nearVoxel(16, 16, 16), farVoxel(23, 16, 16); // one brick, two octants
    v->setVoxel(nearVoxel, Rgba8(200, 10, 10, 255));
    v->setVoxel(farVoxel, Rgba8(10, 200, 10, 255));
    const SplatSource source(*v);
    ASSERT_TRUE(source.grid.enabled());
    RenderSettings s;
    s.camera = Camera(200, 200, 30.0);
    // Seen at 45 degrees: the far voxel 5 voxels further and 6 degrees aside.
    const DVec3 farCentre(23.5, 16.5, 16.5);
    s.camera.lookAt(v->transform().indexToWorld(DVec3(-14.0, 16.5, -14.0)), v->transform().indexToWorld(farCentre));
    const FrameParams fp = makeFrameParams(s, v->transform());
    const StartDepthMap map =
        StartDepthMap::build(source.grid.view(), source.lo, source.hi, fp.rays, fp.width, fp.height, &source.bricks);
    ASSERT_TRUE(map.enabled());
    const PixelProjection<double> projection = PixelProjection<double>::of(fp.rays);
    double x = 0.0, y = 0.0;
    ASSERT_TRUE(projection.project(farCentre, x, y));
    const int px = int(std::lround(x)), py = int(std::lround(y));
    const Ray ray = fp.rays.ray(px, py);
    detail::FirstHitVisitor hit;
    source.octree.march(ray, hit);
    ASSERT_TRUE(hit.hit);
    ASSERT_EQ(hit.span.voxel, farVoxel);
    const float nearDistance = glm::length(Vec3(16.5f) - fp.rays.origin);
    EXPECT_GT(map.at(px, py), nearDistance + 3.0f) << "the far voxel's pixel starts at the near voxel";
    EXPECT_LT(map.at(px, py), hit.span.t0);
}

// The start-depth map may only start rays where nothing lies before: every
// pixel's first voxel (plain walk) begins at least kClearanceVoxels after its
// block's value and ends before its far bound, a block of +infinity has no
// hit at all, and the map must do
// its work (most of the way to the surface skipped, most empty pixels known
// empty, the octree's bricks tighter than whole cubes).
TEST(StartDepthMap, NoRayMeetsAVoxelBeforeItsBlocksDepth)
{
    constexpr int res = 128;
    struct Case {
        DVec3 eye;
        double fov;
        double orthographicWidth = 0.0; ///< > 0: an orthographic camera this wide (world units)
    };
    // Outside, close (cubes reach behind the eye's plane), and inside the
    // bounds; orthographic from outside, and with its image plane through
    // the volume (the voxels behind it are never met).
    const Case cases[] = {{{2.2, 1.4, 2.8}, 40.0},
                          {{0.9, 0.2, 0.7}, 90.0},
                          {{0.05, 0.6, -0.1}, 70.0},
                          {{2.2, 1.4, 2.8}, 40.0, 2.4},
                          {{-0.4, 0.1, 0.3}, 40.0, 1.7}};
    // Scattered voxels everywhere (the hard case), and one torus (where most
    // of the image is known to be empty).
    for (const bool scattered : {true, false}) {
        std::unique_ptr<Volume> v = scattered ? mixedOctree(res) : makeVolume("octree", res);
        if (!scattered) generateInto(*v, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
        const SplatSource source(*v);
        const OctreeView& octree = source.octree;
        const SkipGrid& grid = source.grid;
        const Vec3 &lo = source.lo, &hi = source.hi;
        const OctreeBrickRefinement& bricks = source.bricks;
        ASSERT_TRUE(grid.enabled());
        ASSERT_TRUE(OctreeBrickRefinement::covers(grid.view(), source.accelerated.view));
        for (const Case& c : cases) {
            RenderSettings s;
            s.camera = Camera(160, 120, c.fov);
            s.camera.lookAt(c.eye, DVec3(0.1, 0.0, -0.1));
            if (c.orthographicWidth > 0.0) s.camera.setOrthographic(c.orthographicWidth);
            const FrameParams fp = makeFrameParams(s, v->transform());
            double skippedBy[2] = {0.0, 0.0};
            for (const bool withBricks : {false, true}) {
                const StartDepthMap map = StartDepthMap::build(grid.view(), lo, hi, fp.rays, fp.width, fp.height,
                                                               withBricks ? &bricks : nullptr);
                ASSERT_TRUE(map.enabled());
                double skipped = 0.0, toSurface = 0.0;
                size_t empty = 0, knownEmpty = 0;
                for (int y = 0; y < fp.height; ++y)
                    for (int x = 0; x < fp.width; ++x) {
                        const Ray ray = fp.rays.ray(x, y);
                        detail::FirstHitVisitor hit;
                        octree.march(ray, hit);
                        const float start = map.at(x, y);
                        if (!hit.hit) {
                            ++empty;
                            if (std::isinf(start)) ++knownEmpty;
                            continue;
                        }
                        // Clear: the point at `start` is at least the clearance
                        // (L-infinity) from the voxel entered at t0.
                        const float inf = std::max({std::fabs(ray.dir.x), std::fabs(ray.dir.y), std::fabs(ray.dir.z)});
                        ASSERT_LE(start, hit.span.t0 - float(StartDepthMap::kClearanceVoxels) / inf)
                            << "eye " << c.eye.x << " bricks " << withBricks << " pixel " << x << "," << y;
                        // And the whole first voxel lies before the block's far bound.
                        const Vec3 vlo(float(hit.span.voxel.x), float(hit.span.voxel.y), float(hit.span.voxel.z));
                        float v0 = 0.0f, v1 = 0.0f;
                        ASSERT_TRUE(clipRayToBox(ray, vlo, vlo + Vec3(1.0f), v0, v1));
                        ASSERT_LE(v1, map.farAt(x, y)) << "eye " << c.eye.x << " pixel " << x << "," << y;
                        skipped += std::max(0.0f, start);
                        toSurface += hit.span.t0;
                    }
                skippedBy[withBricks ? 1 : 0] = skipped;
                if (c.eye.x > 1.0) {
                    const double share = (scattered ? 0.7 : 0.85) + (withBricks ? 0.05 : 0.0);
                    EXPECT_GT(skipped, share * toSurface) << skipped << " of " << toSurface << " bricks " << withBricks;
                    if (!scattered) {
                        EXPECT_GT(knownEmpty, empty / 2) << knownEmpty << " of " << empty;
                    }
                }
            }
            EXPECT_GT(skippedBy[1], skippedBy[0]) << "eye " << c.eye.x; // the bricks' boxes are tighter
        }
    }
}

// Coverage::Areas (the light clearance maps' lookup by the pixel a point
// rounds to): on an image whose pixels span ten voxels each, no voxel on
// the line from the eye to any point lies before the block of the pixel the
// point rounds to — where a map that covers pixel centres only (the camera
// frames') misses voxels between the centres, which the test also checks,
// so that it could tell the two apart.
TEST(StartDepthMap, AreasCoverEveryPointThatRoundsToThePixel)
{
    constexpr int res = 128;
    std::unique_ptr<Volume> v = mixedOctree(res);
    const SplatSource source(*v);
    ASSERT_TRUE(source.grid.enabled());
    RenderSettings s;
    s.camera = Camera(12, 9, 40.0);
    s.camera.lookAt(DVec3(2.2, 1.4, 2.8), DVec3(0.1, 0.0, -0.1));
    const FrameParams fp = makeFrameParams(s, v->transform());
    const PixelProjection<double> projection = PixelProjection<double>::of(fp.rays);
    ASSERT_TRUE(projection.valid);
    int missed[2] = {0, 0}, blocked = 0;
    for (const StartDepthMap::Coverage coverage : {StartDepthMap::Coverage::Areas, StartDepthMap::Coverage::Centres}) {
        const StartDepthMap map = StartDepthMap::build(source.grid.view(), source.lo, source.hi, fp.rays, fp.width,
                                                       fp.height, &source.bricks, coverage);
        ASSERT_TRUE(map.enabled());
        std::mt19937 rng(11);
        std::uniform_real_distribution<float> pos(0.0f, float(res));
        for (int i = 0; i < 20000; ++i) {
            const Vec3 p(pos(rng), pos(rng), pos(rng));
            double x = 0.0, y = 0.0;
            if (!projection.project(DVec3(p), x, y)) continue;
            const int px = int(std::floor(x + 0.5)), py = int(std::floor(y + 0.5));
            if (px < 0 || py < 0 || px >= fp.width || py >= fp.height) continue;
            Ray ray;
            ray.origin = fp.rays.origin;
            const float distance = glm::length(p - ray.origin);
            ray.dir = (p - ray.origin) / distance;
            ray.tmax = distance;
            detail::FirstHitVisitor hit;
            source.octree.march(ray, hit);
            if (!hit.hit) continue;
            const bool areas = coverage == StartDepthMap::Coverage::Areas;
            blocked += areas ? 1 : 0;
            if (hit.span.t0 < map.at(px, py)) ++missed[areas ? 0 : 1];
        }
    }
    EXPECT_GT(blocked, 2000) << "the lines must meet voxels for the test to mean anything";
    EXPECT_EQ(missed[0], 0) << "voxels before the depth of the pixel their point rounds to";
    EXPECT_GT(missed[1], 0) << "a centres-only map should miss some: the case does not tell the two apart";
}
