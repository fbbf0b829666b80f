// test_scene.cpp — CSG scenes, palettes, scene files and --shape specs.
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/procedural/generate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace vdbvox;

namespace {

DenseVolume grid(int res)
{
    return DenseVolume(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
}

Colouring constant(Rgba8 c)
{
    Colouring k;
    k.colour = c;
    return k;
}

std::shared_ptr<const SceneNode> specs(std::vector<std::string> s, Rgba8 colour = Rgba8(9, 9, 9, 255))
{
    return parseShapeSpecs(s, constant(colour));
}

/// The voxels a predicate on voxel centres selects, counted by brute force.
size_t countWhere(int res, const std::function<bool(const DVec3&)>& inside)
{
    const Transform xform(2.0 / res, DVec3(-1.0));
    size_t n = 0;
    for (int x = 0; x < res; ++x)
        for (int y = 0; y < res; ++y)
            for (int z = 0; z < res; ++z) n += inside(xform.voxelCenter(Coord(x, y, z))) ? 1 : 0;
    return n;
}

std::string sceneError(const std::string& text)
{
    try {
        parseSceneText(text, "scene.json", Colouring());
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "accepted: " << text;
    return {};
}

} // namespace

// A union painted layer by layer equals generating the layers one after the
// other into the same volume (later layers overwrite): same voxels, same colours.
TEST(Scene, UnionEqualsSequentialGenerationWithLaterLayersOnTop)
{
    DenseVolume scene = grid(48), sequential = grid(48);
    generateInto(scene, *specs({"sphere:radius=0.6,color=255;0;0", "box:half_size=0.3;0.8;0.3,color=0;0;255"}));
    generateInto(sequential, *makeShape("sphere", parseShapeParams("radius=0.6")), Rgba8(255, 0, 0, 255));
    generateInto(sequential, *makeShape("box", parseShapeParams("half_size=0.3;0.8;0.3")), Rgba8(0, 0, 255, 255));
    ASSERT_EQ(scene.activeVoxelCount(), sequential.activeVoxelCount());
    size_t mismatches = 0;
    sequential.forEachActive([&](const Coord& c, Rgba8 v) { mismatches += scene.getVoxel(c) == v ? 0 : 1; });
    EXPECT_EQ(mismatches, 0u);
    EXPECT_EQ(scene.getVoxel(Coord(24, 24, 24)), Rgba8(0, 0, 255, 255)) << "the box paints over the sphere";
}

TEST(Scene, DifferenceAndIntersectionSelectExactlyTheirVoxels)
{
    const int res = 40;
    auto inSphere = [](const DVec3& p) { return glm::length(p) - 0.7 <= 0.0; };
    auto inSlab = [](const DVec3& p) { return std::abs(p.y) <= 0.25; };
    DenseVolume diff = grid(res), inter = grid(res);
    generateInto(diff, *specs({"sphere:radius=0.7", "box:half_size=2;0.25;2,op=difference"}));
    generateInto(inter, *specs({"sphere:radius=0.7", "box:half_size=2;0.25;2,op=intersection"}));
    const size_t expectDiff = countWhere(res, [&](const DVec3& p) { return inSphere(p) && !inSlab(p); });
    const size_t expectInter = countWhere(res, [&](const DVec3& p) { return inSphere(p) && inSlab(p); });
    EXPECT_EQ(diff.activeVoxelCount(), expectDiff);
    EXPECT_EQ(inter.activeVoxelCount(), expectInter);
    EXPECT_GT(expectDiff, 1000u);
    EXPECT_GT(expectInter, 1000u);
    // The cut keeps the colour of what it cuts.
    EXPECT_EQ(diff.getVoxel(Coord(20, 30, 20)), Rgba8(9, 9, 9, 255));
}

// A scene of distances steps along its rows past the centres its distance
// vouches for (generate.cpp); the voxels and colours are exactly those of
// asking every centre of the bound, shape by shape and through CSG with a
// palette, a translation and a shape too thin for a voxel in places — and
// the stepping does its work.  A scene with a sign-only shape asks every
// centre.
TEST(Scene, DistanceScenesSkipOnlyWhatTheirDistanceVouchesFor)
{
    const int res = 48;
    const Transform xform(2.0 / res, DVec3(-1.0));
    const std::vector<std::vector<std::string>> scenes = {
        {"sphere:radius=0.63"},
        {"box:center=0.1;-0.2;0.05,half_size=0.5;0.3;0.61"},
        {"torus:major=0.55,minor=0.03"}, // thinner than a voxel
        {"cylinder:radius=0.4,half_height=0.77"},
        {"torus:palette=rainbow,by=x", "cylinder:op=difference,radius=0.2",
         "sphere:center=0.5;0.5;0,radius=0.35,op=union,palette=terrain,by=y",
         "box:half_size=0.9;0.6;0.9,op=intersection"},
        {"sphere:radius=0.5", "gyroid:op=intersection"},
    };
    for (const auto& spec : scenes) {
        const auto scene = specs(spec);
        DenseVolume v = grid(res);
        const GenerateStats stats = generateInto(v, *scene, 2);
        size_t expected = 0, wrong = 0;
        for (int x = 0; x < res; ++x)
            for (int y = 0; y < res; ++y)
                for (int z = 0; z < res; ++z) {
                    const Coord c(x, y, z);
                    const DVec3 p = xform.voxelCenter(c);
                    const bool inside = scene->signedDistance(p) <= 0.0;
                    expected += inside ? 1 : 0;
                    const Rgba8 want = inside ? scene->colourAt(p).normalized() : Rgba8();
                    wrong += v.getVoxel(c) == want ? 0 : 1;
                }
        EXPECT_EQ(wrong, 0u) << spec[0];
        EXPECT_EQ(stats.voxelsSet, expected) << spec[0];
        EXPECT_GT(expected, 50u) << spec[0];
        // The centres generate asks without stepping: its candidate box, the
        // scene's bounds widened by a voxel for rounding.
        DVec3 lo, hi;
        scene->worldBounds(lo, hi);
        const DVec3 ilo = xform.worldToIndex(lo), ihi = xform.worldToIndex(hi);
        double bound = 1.0;
        for (int a = 0; a < 3; ++a)
            bound *= std::min(std::ceil(ihi[a] - 0.5) + 1.0, double(res - 1)) -
                     std::max(std::floor(ilo[a] - 0.5) - 1.0, 0.0) + 1.0;
        if (scene->boundsDistance()) {
            EXPECT_LE(double(stats.voxelsEvaluated), bound) << spec[0];
            // The thin ring leaves most of its bound far from any surface:
            // most of it goes unasked.
            if (spec[0] == "torus:major=0.55,minor=0.03") {
                EXPECT_LT(double(stats.voxelsEvaluated), 0.5 * bound) << spec[0];
            }
        } else {
            EXPECT_EQ(spec.back(), "gyroid:op=intersection");
            EXPECT_EQ(double(stats.voxelsEvaluated), bound) << spec[0];
        }
    }
}

TEST(Scene, GenerationDoesNotDependOnThreadCount)
{
    const auto s = specs({"torus:palette=rainbow,by=x", "cylinder:op=difference,radius=0.2"});
    DenseVolume a = grid(40), b = grid(40);
    generateInto(a, *s, 1);
    generateInto(b, *s, 3);
    ASSERT_EQ(a.activeVoxelCount(), b.activeVoxelCount());
    size_t mismatches = 0;
    a.forEachActive([&](const Coord& c, Rgba8 v) { mismatches += b.getVoxel(c) == v ? 0 : 1; });
    EXPECT_EQ(mismatches, 0u);
}

TEST(Scene, PaletteRampsFollowHeightAndDensity)
{
    const Palette grey = Palette::named("grey");
    EXPECT_EQ(grey.at(0.0), Rgba8(24, 24, 24, 255));
    EXPECT_EQ(grey.at(1.0), Rgba8(240, 240, 240, 255));
    EXPECT_EQ(grey.at(0.5), Rgba8(132, 132, 132, 255));
    EXPECT_EQ(grey.at(-3.0), grey.at(0.0)) << "clamped";

    // By height over the box's own extent: the bottom layer is the first stop,
    // the top layer the last, and brightness rises monotonically in between.
    DenseVolume v = grid(32);
    generateInto(v, *specs({"box:half_size=0.5;0.5;0.5,palette=grey,by=height,range=-0.5;0.5"}));
    int previous = -1;
    for (int y = 8; y < 24; ++y) {
        const Rgba8 c = v.getVoxel(Coord(16, y, 16));
        ASSERT_FALSE(c.isEmpty()) << y;
        EXPECT_GT(int(c.r()), previous) << "row " << y;
        previous = c.r();
    }
    EXPECT_LT(int(v.getVoxel(Coord(16, 8, 16)).r()), 40);
    EXPECT_GT(int(v.getVoxel(Coord(16, 23, 16)).r()), 220);

    // By density (depth inside): a ball is brightest at its centre.
    DenseVolume d = grid(32);
    generateInto(d, *specs({"sphere:radius=0.8,palette=grey,by=density,range=0;0.8"}));
    EXPECT_GT(int(d.getVoxel(Coord(16, 16, 16)).r()), 200);
    EXPECT_LT(int(d.getVoxel(Coord(16, 16, 3)).r()), 60);
    EXPECT_THROW(Palette::named("viridis"), UsageError);
}

TEST(Scene, FileFoldsLayersGroupsAndTranslations)
{
    const std::string text = R"({
      // comments are allowed
      "resolution": 40,
      "shapes": [
        {"group": [
            {"shape": "sphere", "radius": 0.5, "color": "#ff0000"},
            {"shape": "box", "half_size": [2, 0.2, 2], "op": "difference"}
         ],
         "translate": [0.25, 0, 0]},
        {"shape": "box", "center": [-0.75, 0, 0], "half_size": [0.1, 0.1, 0.1], "color": [0, 255, 0, 255]}
      ]
    })";
    const Scene scene = parseSceneText(text, "inline", Colouring());
    EXPECT_EQ(scene.resolution, 40);
    DenseVolume v = grid(40);
    generateInto(v, *scene.root);
    const size_t expected = countWhere(40, [](const DVec3& p) {
        const bool ball = glm::length(p - DVec3(0.25, 0, 0)) <= 0.5 && std::abs(p.y) > 0.2;
        const DVec3 q = glm::abs(p - DVec3(-0.75, 0, 0));
        return ball || (q.x <= 0.1 && q.y <= 0.1 && q.z <= 0.1);
    });
    EXPECT_EQ(v.activeVoxelCount(), expected);
    EXPECT_EQ(v.getVoxel(Coord(25, 27, 20)), Rgba8(255, 0, 0, 255)); // world (0.275, 0.375, 0.025)
    EXPECT_EQ(v.getVoxel(Coord(5, 20, 20)), Rgba8(0, 255, 0, 255));
}

// Every meaning error names the line and column of the offending value.
TEST(Scene, FileErrorsNameLineAndColumn)
{
    EXPECT_EQ(sceneError("{\n \"shapes\": [\n  {\"shape\": \"sphere\", \"radius\": -1}\n ]\n}"),
              "scene.json:3:33: shape parameter 'radius' must be positive, got -1");
    EXPECT_EQ(
        sceneError("{\"shapes\": [{\"shape\": \"sphre\"}]}"),
        "scene.json:1:23: unknown shape 'sphre' (known: sphere, box, torus, cylinder, gyroid, heightfield, noise, "
        "scatter, menger)");
    EXPECT_NE(sceneError("{\n\"shapes\": [\n{\"shape\": \"box\",\n \"half_sise\": 1}]}")
                  .find("scene.json:4:15: shape 'box' has no parameter 'half_sise' (valid: center, half_size)"),
              std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": [{\"shape\": \"box\"}],\n \"colour\": 1}")
                  .find("scene.json:2:12: unknown key \"colour\""),
              std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": [{\"shape\": \"box\" \"op\": 1}]}").find("scene.json:1:32: invalid JSON"),
              std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": [{\"shape\": \"box\", \"op\": \"xor\"}]}").find("unknown CSG op 'xor'"),
              std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": []}").find("non-empty list"), std::string::npos);
    EXPECT_NE(sceneError("[1, 2]").find("scene.json:1:1: a scene file is a JSON object"), std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": [{\"shape\": \"box\", \"color\": [1, 2, 256]}]}").find("a colour is"),
              std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": [{\"shape\": \"box\", \"group\": []}]}").find("exactly one of"),
              std::string::npos);
    EXPECT_NE(
        sceneError("{\"shapes\": [{\"shape\": \"box\", \"palette\": \"plaid\"}]}").find("unknown palette 'plaid'"),
        std::string::npos);
    EXPECT_NE(sceneError("{\"shapes\": [{\"shape\": \"box\", \"center\": [1, \"a\", 2]}]}").find("must hold numbers"),
              std::string::npos);
    EXPECT_NE(sceneError("{\"resolution\": 0, \"shapes\": [{\"shape\": \"box\"}]}").find("1..65536"),
              std::string::npos);
    EXPECT_NE(sceneError("").find("invalid JSON"), std::string::npos);

    // Nesting deeper than the limit is refused, not a stack overflow.
    std::string deep = "{\"shapes\": [";
    for (int i = 0; i < 200; ++i) deep += "{\"group\": [";
    deep += "{\"shape\": \"box\"}";
    for (int i = 0; i < 200; ++i) deep += "]}";
    deep += "]}";
    EXPECT_NE(sceneError(deep).find("groups nest deeper than 64"), std::string::npos);
}

TEST(Scene, ShapeSpecErrorsNameTheSpec)
{
    auto message = [](const std::string& spec) {
        try {
            specs({spec});
        } catch (const UsageError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ(message("sphere:op=xor"),
              "--shape 'sphere:op=xor': unknown CSG op 'xor' (known: union, intersection, difference)");
    EXPECT_NE(message("box:color=1;2").find("color is r;g;b[;a]"), std::string::npos);
    EXPECT_NE(message("box:color=1;2;999").find("integers 0..255"), std::string::npos);
    EXPECT_NE(message("box:range=1;0,by=x").find("lo < hi"), std::string::npos);
    EXPECT_NE(message("box:by=colour").find("unknown palette index 'colour'"), std::string::npos);
    EXPECT_NE(message("teapot").find("unknown shape 'teapot'"), std::string::npos);
    EXPECT_EQ(message("box:half_size=0.5;0.5;0.5,op=union,color=1;2;3"), "accepted");
}
