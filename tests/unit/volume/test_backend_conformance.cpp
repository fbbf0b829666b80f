// test_backend_conformance.cpp — every backend, the same voxels in, the same
// answers out.  A new backend joins with one line in INSTANTIATE_TEST_SUITE_P.
#include "render_lanes.h"
#include "test_util.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/base/system.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

using namespace vdbvox;

namespace {

class BackendConformance : public ::testing::TestWithParam<std::string> {
protected:
    const BackendEntry& backend() const { return BackendRegistry::global().require(GetParam()); }
    std::unique_ptr<Volume> make(int res = 64) const
    {
        return backend().create(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
    }
};

/// Random voxels with a fixed seed, some overwritten and some erased again.
std::map<Coord, Rgba8> randomEdits(Volume& v, uint32_t seed, int count, int res)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> pos(0, res - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    std::map<Coord, Rgba8> truth;
    for (int i = 0; i < count; ++i) {
        const Coord c(pos(rng), pos(rng), pos(rng));
        Rgba8 value(uint8_t(byte(rng)), uint8_t(byte(rng)), uint8_t(byte(rng)), uint8_t(byte(rng)));
        if (i % 7 == 0) value = Rgba8(); // erase
        v.setVoxel(c, value);
        if (value.isEmpty()) truth.erase(c);
        else truth[c] = value;
    }
    return truth;
}

/// The lit first-hit frame the torus parity tests render: 80x60, one light, shadows.
RenderSettings torusView(const Volume& reference)
{
    RenderSettings s;
    s.camera = Camera(80, 60, 50.0);
    s.camera.lookAt(DVec3(1.4, 1.1, 2.2), DVec3(0, 0, 0));
    s.lights = {autoLight(reference.worldBounds(), s.camera)};
    s.shadows = true;
    s.threads = 2;
    return s;
}

/// A width x height view from one of the parity tests' kinds of camera, k-th
/// of its kind: "outside" (`outside` units along a random direction),
/// "below", "grazing" (along the sphere's top) or "inside"; lit by the light
/// they share, 2 threads.  `direction()` is drawn only where the camera needs it.
template <class Direction>
RenderSettings parityView(const std::string& kind, int k, double outside, int width, int height, Direction&& direction)
{
    DVec3 eye;
    if (kind == "outside") eye = direction() * outside;
    else if (kind == "below") eye = DVec3(0.05 * k, -2.5, 0.1) + direction() * 0.2;
    else if (kind == "grazing") eye = DVec3(2.5, 0.7 + 0.01 * k, -0.3 * k);
    else eye = direction() * 0.3;
    RenderSettings s;
    s.camera = Camera(width, height, 55.0);
    s.camera.lookAt(eye, kind == "grazing" ? DVec3(-1.0, 0.7, 0.0) : DVec3(0.05, 0.02, -0.03));
    PointLight light;
    light.position = Vec3(1.5f, 2.5f, 1.0f);
    s.lights = {light};
    s.threads = 2;
    return s;
}

} // namespace

TEST_P(BackendConformance, RandomEditsMatchAReferenceMap)
{
    const int res = 64;
    auto v = make(res);
    const auto truth = randomEdits(*v, 1234, 5000, res);
    EXPECT_EQ(v->activeVoxelCount(), truth.size());
    CoordBBox expectedBounds;
    for (const auto& [c, value] : truth) {
        EXPECT_EQ(v->getVoxel(c), value);
        expectedBounds.expand(c);
    }
    EXPECT_EQ(v->bounds(), expectedBounds);
    // forEachActive: every voxel exactly once (in the backend's own order).
    std::map<Coord, Rgba8> seen;
    size_t visited = 0;
    v->forEachActive([&](const Coord& c, Rgba8 value) {
        EXPECT_TRUE(seen.emplace(c, value).second) << "visited twice";
        ++visited;
    });
    EXPECT_EQ(visited, truth.size());
    EXPECT_EQ(seen, truth);
    EXPECT_EQ(v->getVoxel(Coord(-5, 0, 0)), Rgba8()) << "outside the extent reads empty";
}

// Large enough for every backend's parallel bulk path; duplicates with
// different colours check that the later record wins.
TEST_P(BackendConformance, LargeBatchWithDuplicatesLaterWins)
{
    const int res = 128;
    auto v = make(res);
    std::mt19937 rng(42);
    std::uniform_int_distribution<int> pos(0, res - 1);
    std::vector<VoxelRecord> records;
    std::map<Coord, Rgba8> truth;
    for (int i = 0; i < 300000; ++i) {
        const Coord c(pos(rng), pos(rng) / 2, pos(rng) / 2); // a denser quarter: many duplicates
        const Rgba8 value(uint8_t(i), uint8_t(i >> 8), uint8_t(i >> 16), uint8_t(1 + i % 255));
        records.push_back({c, value});
        truth[c] = value;
    }
    v->insertBatch(records.data(), records.size());
    ASSERT_EQ(v->activeVoxelCount(), truth.size());
    for (const auto& [c, value] : truth) ASSERT_EQ(v->getVoxel(c), value);
}

TEST_P(BackendConformance, ErasingEverythingLeavesAnEmptyVolume)
{
    auto v = make(16);
    v->setVoxel(Coord(1, 1, 1), Rgba8(1, 2, 3, 4));
    v->setVoxel(Coord(15, 15, 15), Rgba8(1, 2, 3, 4));
    v->setVoxel(Coord(15, 15, 15), Rgba8(9, 9, 9, 0)); // alpha 0 erases
    EXPECT_EQ(v->bounds(), CoordBBox(Coord(1, 1, 1), Coord(1, 1, 1)));
    v->setVoxel(Coord(1, 1, 1), Rgba8());
    EXPECT_EQ(v->activeVoxelCount(), 0u);
    EXPECT_TRUE(v->bounds().empty());
}

// Bounds follow erasures: an interior voxel leaves them, a face voxel
// shrinks them (the dense backend only rescans for the latter).
TEST_P(BackendConformance, BoundsShrinkOnlyWhenAFaceVoxelIsErased)
{
    auto v = make(32);
    for (int x = 4; x <= 20; ++x)
        for (int y = 6; y <= 9; ++y) v->setVoxel(Coord(x, y, 11), Rgba8(200, 100, 50, 255));
    v->setVoxel(Coord(12, 7, 11), Rgba8());
    EXPECT_EQ(v->bounds(), CoordBBox(Coord(4, 6, 11), Coord(20, 9, 11)));
    for (int y = 6; y <= 9; ++y) v->setVoxel(Coord(20, y, 11), Rgba8());
    EXPECT_EQ(v->bounds(), CoordBBox(Coord(4, 6, 11), Coord(19, 9, 11)));
    const VoxelRecord erase[] = {{Coord(4, 6, 11), Rgba8()},
                                 {Coord(4, 7, 11), Rgba8()},
                                 {Coord(4, 8, 11), Rgba8()},
                                 {Coord(4, 9, 11), Rgba8()},
                                 {Coord(10, 6, 11), Rgba8()}};
    v->insertBatch(erase, 5);
    EXPECT_EQ(v->bounds(), CoordBBox(Coord(5, 6, 11), Coord(19, 9, 11)));
    EXPECT_EQ(v->activeVoxelCount(), uint64_t(17 * 4 - 1 - 4 - 5));
}

TEST_P(BackendConformance, SaveLoadRoundTrip)
{
    test::TempDir dir;
    auto v = make(32);
    const auto truth = randomEdits(*v, 99, 800, 32);
    const std::string path = dir.file("v" + backend().extensions.front());
    v->save(path);
    const auto w = BackendRegistry::global().open(path);
    EXPECT_STREQ(w->backendName(), v->backendName());
    EXPECT_EQ(w->transform(), v->transform());
    EXPECT_EQ(w->activeVoxelCount(), truth.size());
    for (const auto& [c, value] : truth) EXPECT_EQ(w->getVoxel(c), value);
}

// Stored normals travel with every backend's own file and with conversions,
// code for code, and shade the same image in every backend.
TEST_P(BackendConformance, StoredNormalsSurviveSaveLoadConvertAndRenderAlike)
{
    test::TempDir dir;
    auto v = make(48);
    const auto leaf = makeLeaf(makeShape("torus", {}), Colouring());
    generateInto(*v, *leaf);
    const uint64_t stored = storeSceneNormals(*v, *leaf);
    ASSERT_GT(stored, 500u);
    ASSERT_LT(stored, v->activeVoxelCount()) << "interior voxels carry none";
    // Contours too (a mesh's, in real use): narrow slabs at varied depths,
    // so first-hit rays pass over voxels and every backend must pass the
    // same ones.  Every fourth voxel keeps none (culls nothing).
    std::vector<NormalRecord> withContours = v->normals()->records();
    for (size_t i = 0; i < withContours.size(); ++i) {
        const uint32_t lo = uint32_t(i * 37u % 180u);
        if (i % 4 != 0) withContours[i].contour = uint16_t(lo | ((lo + 60u) << 8));
    }
    v->setNormals(NormalField::build(withContours));
    ASSERT_TRUE(v->normals()->hasContours());
    const std::vector<NormalRecord> truth = v->normals()->records();
    const std::string path = dir.file("n" + backend().extensions.front());
    v->save(path);
    const auto w = BackendRegistry::global().open(path);
    ASSERT_TRUE(w->normals()) << path << " lost its normals";
    const std::vector<NormalRecord> back = w->normals()->records();
    ASSERT_EQ(back.size(), truth.size());
    for (size_t i = 0; i < truth.size(); ++i) {
        EXPECT_EQ(back[i].coord, truth[i].coord);
        EXPECT_EQ(back[i].code, truth[i].code) << "at " << truth[i].coord.x << "," << truth[i].coord.y;
        EXPECT_EQ(back[i].contour, truth[i].contour) << "at " << truth[i].coord.x << "," << truth[i].coord.y;
    }
    DenseVolume reference(v->extent(), v->transform());
    generateInto(reference, *leaf);
    const auto converted = convertVolume(*w, BackendRegistry::global().require("dense"));
    ASSERT_TRUE(converted->normals());
    EXPECT_EQ(converted->normals()->count(), truth.size());

    RenderSettings s = torusView(reference);
    s.storedNormals = w->normals()->view();
    const RenderResult a = CpuRenderer().render(w->view(), w->transform(), s);
    const RenderResult b = CpuRenderer().render(reference.view(), reference.transform(), s);
    // Bit for bit in every backend: the same voxels, normals and transform
    // (the .vdb once lost the voxel size's last bit, and ~150 silhouette
    // pixels moved by 1e-7; test_vdb TransformRoundTripsBitForBit).
    EXPECT_EQ(w->transform(), reference.transform());
    std::string first;
    EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << first;
    const auto plain = w->normals()->withoutContours();
    s.storedNormals = plain->view();
    const RenderResult uncut = CpuRenderer().render(w->view(), w->transform(), s);
    EXPECT_GT(test::countDifferentPixels(a.image, uncut.image), 100u) << "the contours let rays pass voxels";
    s.storedNormals = NormalView();
    const RenderResult faces = CpuRenderer().render(reference.view(), reference.transform(), s);
    EXPECT_GT(test::countDifferentPixels(a.image, faces.image), 500u) << "the stored normals shade differently";
}

TEST_P(BackendConformance, FirstHitRenderMatchesDense)
{
    auto v = make(48);
    const auto torus = makeShape("torus", {});
    generateInto(*v, *torus, Rgba8(220, 120, 40, 255));
    DenseVolume reference(v->extent(), v->transform());
    generateInto(reference, *torus, Rgba8(220, 120, 40, 255));
    ASSERT_EQ(v->activeVoxelCount(), reference.activeVoxelCount());

    RenderSettings s = torusView(reference);
    const RenderResult a = CpuRenderer().render(v->view(), v->transform(), s);
    const RenderResult b = CpuRenderer().render(reference.view(), reference.transform(), s);
    // Exact: the same voxels give the same first hit and the same face normal.
    std::string first;
    EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << first;
}

// An extent whose corner is negative and not a multiple of any node size:
// hierarchical views must align their cells as the backend does.
TEST_P(BackendConformance, OffsetExtentRenderMatchesDense)
{
    const CoordBBox extent(Coord(-37, -21, -50), Coord(10, 26, -3)); // 48^3
    const Transform xform(2.0 / 48, DVec3(-1.0));
    auto v = backend().create(extent, xform);
    DenseVolume reference(extent, xform);
    // The extent's voxels cover world [-1,1]^3 shifted by the corner; place the
    // shapes there.
    for (Volume* target : {v.get(), static_cast<Volume*>(&reference)}) {
        generateInto(*target, *makeShape("sphere", parseShapeParams("center=-1.54;-0.875;-2.08,radius=0.7")),
                     Rgba8(90, 160, 250, 255));
        generateInto(*target, *makeShape("sphere", parseShapeParams("center=-1.54;-0.875;-2.08,radius=0.62")),
                     Rgba8(0, 0, 0, 0));
    }
    ASSERT_GT(reference.activeVoxelCount(), 1000u);
    ASSERT_EQ(v->activeVoxelCount(), reference.activeVoxelCount());
    RenderSettings s;
    s.camera = autoFrameCamera(reference.worldBounds(), 96, 64, 40.0);
    s.lights = {autoLight(reference.worldBounds(), s.camera)};
    s.threads = 2;
    const RenderResult a = CpuRenderer().render(v->view(), v->transform(), s),
                       b = CpuRenderer().render(reference.view(), reference.transform(), s);
    std::string first;
    EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << first;
}

// Random cameras — outside, below, grazing and inside the model — in every
// mode with shadows: the same pixels as dense, bit for bit.  The scene has
// uniform regions large enough for the octree to merge (a solid sphere with a
// shell of another colour, a carved box), so its walks group voxels into cells
// where dense steps voxel by voxel: sums must not depend on the grouping.
TEST_P(BackendConformance, RandomCamerasInEveryModeMatchDense)
{
    auto v = make(64);
    DenseVolume reference(v->extent(), v->transform());
    for (Volume* target : {v.get(), static_cast<Volume*>(&reference)}) {
        generateInto(*target, *makeShape("sphere", parseShapeParams("radius=0.7")), Rgba8(90, 160, 250, 200));
        generateInto(*target, *makeShape("sphere", parseShapeParams("radius=0.5")), Rgba8(250, 200, 40, 255));
        generateInto(*target, *makeShape("box", parseShapeParams("center=0.3;-0.4;0.2,half_size=0.3;0.25;0.6")),
                     Rgba8(200, 60, 60, 90));
        generateInto(*target, *makeShape("sphere", parseShapeParams("center=0.4;0.4;0.4,radius=0.3")),
                     Rgba8(0, 0, 0, 0));
    }
    ASSERT_EQ(v->activeVoxelCount(), reference.activeVoxelCount());
    std::mt19937 rng(2026);
    std::normal_distribution<double> gauss;
    auto direction = [&] {
        DVec3 d(gauss(rng), gauss(rng), gauss(rng));
        return glm::normalize(d);
    };
    const RenderMode modes[] = {RenderMode::First, RenderMode::Average, RenderMode::Max, RenderMode::Accumulate};
    int trial = 0;
    for (const char* where : {"outside", "below", "grazing", "inside"})
        for (int k = 0; k < 4; ++k, ++trial) {
            RenderSettings s = parityView(where, k, 2.0 + k * 0.7, 64, 48, direction);
            s.shadows = true;
            s.mode = modes[trial % 4];
            const RenderResult a = CpuRenderer().render(v->view(), v->transform(), s);
            const RenderResult b = CpuRenderer().render(reference.view(), reference.transform(), s);
            std::string first;
            EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u)
                << where << " camera " << k << ", mode " << renderModeName(s.mode) << ": " << first;
        }
}

// First-hit walks sixteen, eight or four rays at a time in SIMD lanes
// (render/src/packet_march.h) against one ray at a time: the same pixels and
// the same steps per pixel, bit for bit, from random cameras outside, below,
// grazing and inside (perspective and orthographic), with shadows from one
// light and from two, through a
// scene of merged uniform cells
// (cell steps in the lanes) and through stored normals with narrow contours
// (rays pass voxels and go on).  The frame is no multiple of the tile or the
// packet, so partial packets are walked too.
TEST_P(BackendConformance, PacketWalksAreTheSingleRayWalks)
{
    auto layered = make(64);
    generateInto(*layered, *makeShape("sphere", parseShapeParams("radius=0.7")), Rgba8(90, 160, 250, 255));
    generateInto(*layered, *makeShape("box", parseShapeParams("center=0.3;-0.4;0.2,half_size=0.3;0.25;0.6")),
                 Rgba8(200, 60, 60, 255));
    generateInto(*layered, *makeShape("sphere", parseShapeParams("center=0.4;0.4;0.4,radius=0.3")), Rgba8(0, 0, 0, 0));
    auto contoured = make(48);
    const auto leaf = makeLeaf(makeShape("torus", {}), Colouring());
    generateInto(*contoured, *leaf);
    ASSERT_GT(storeSceneNormals(*contoured, *leaf), 500u);
    std::vector<NormalRecord> records = contoured->normals()->records();
    for (size_t i = 0; i < records.size(); ++i) {
        const uint32_t lo = uint32_t(i * 37u % 180u);
        if (i % 4 != 0) records[i].contour = uint16_t(lo | ((lo + 60u) << 8));
    }
    contoured->setNormals(NormalField::build(records));

    const bool walksBricks = GetParam() != "dense";
    const std::vector<RaySimd> lanes = test::laneCopiesOfThisCpu();
    std::mt19937 rng(77);
    std::normal_distribution<double> gauss;
    auto direction = [&] { return glm::normalize(DVec3(gauss(rng), gauss(rng), gauss(rng))); };
    int packetFrames = 0;
    for (const Volume* v : {static_cast<const Volume*>(layered.get()), static_cast<const Volume*>(contoured.get())})
        for (const char* where : {"outside", "below", "grazing", "inside"})
            for (int k = 0; k < 6; ++k) {
                // Cameras 3-5 shade the layered scene by its gradient normals.
                const bool gradient = k >= 3;
                if (gradient && v->normals()) continue;
                RenderSettings s = parityView(where, k, 2.2 + k, 67, 45, direction);
                // Cameras 1 and 5 are orthographic (their rays set up in lanes too).
                if (k == 1 || k == 5) s.camera.setOrthographic(2.6);
                s.gradientNormals = gradient;
                s.shadows = k % 3 != 1;
                if (k % 3 >= 1) {
                    // Unshadowed frames light their hits in lanes, shadowed
                    // ones set their shadow rays up in lanes light by light: a
                    // second, coloured light whose influence fades within the
                    // volume.
                    PointLight fading;
                    fading.position = Vec3(-1.2f, 0.4f, 1.6f);
                    fading.colour = Vec3(0.9f, 0.5f, 0.3f);
                    fading.intensity = 1.5f;
                    fading.radius = 3.0f;
                    s.lights.push_back(fading);
                }
                if (k == 2) {
                    // As many lights as a frame takes (FrameParams::lights),
                    // round the volume: every light's bit of a hit in a round.
                    for (int l = int(s.lights.size()); l < kMaxLights; ++l) {
                        PointLight around;
                        const float a = 0.8f * float(l);
                        around.position = Vec3(2.0f * std::cos(a), 1.5f - 0.4f * float(l), 2.0f * std::sin(a));
                        around.intensity = 0.3f;
                        s.lights.push_back(around);
                    }
                }
                if (v->normals()) s.storedNormals = v->normals()->view();
                s.keepStepImage = true;
                // Tiles of 64 x 64 pixels hold more hits than one round of
                // deferred shadow rays (packet_march.h, DeferredHits).
                s.tileSize = k % 3 == 2 ? 64 : 16;
                s.simd = RaySimd::Off;
                // The walks' steps depend on the light's clearance map, which
                // is coarse for a light's first frame and fine from its second
                // on (frame_acceleration.h): a first frame, so that all the
                // frames compared find the fine one.
                if (s.shadows) CpuRenderer().render(v->view(), v->transform(), s);
                const RenderResult single = CpuRenderer().render(v->view(), v->transform(), s);
                EXPECT_EQ(single.traversal, "single rays");
                for (RaySimd simd : lanes) {
                    s.simd = simd;
                    const RenderResult packed = CpuRenderer().render(v->view(), v->transform(), s);
                    const std::string what = std::string(where) + " camera " + std::to_string(k) + ", " +
                                             raySimdName(simd) + (v->normals() ? ", stored normals" : "") +
                                             (gradient ? ", gradient normals" : "");
                    std::string first;
                    EXPECT_EQ(test::countDifferentPixels(packed.image, single.image, &first), 0u)
                        << what << ": " << first;
                    EXPECT_EQ(packed.steps, single.steps) << what << ": the steps per pixel differ";
                    EXPECT_EQ(packed.totalSteps, single.totalSteps) << what;
                    if (walksBricks) {
                        EXPECT_NE(packed.traversal, "single rays") << what;
                        ++packetFrames;
                    } else {
                        EXPECT_EQ(packed.traversal, "single rays") << what << ": dense walks no bricks";
                    }
                }
            }
    if (walksBricks) {
        EXPECT_GE(packetFrames, 36);
    }
}

TEST_P(BackendConformance, WritesOutsideTheExtentAreRefused)
{
    auto v = make(8);
    EXPECT_THROW(v->setVoxel(Coord(8, 0, 0), Rgba8(1, 1, 1, 1)), Error);
    EXPECT_THROW(v->setVoxel(Coord(0, -1, 0), Rgba8(1, 1, 1, 1)), Error);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, BackendConformance,
                         ::testing::Values(std::string("dense"), std::string("octree"), std::string("dag"),
                                           std::string("vdb")),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
