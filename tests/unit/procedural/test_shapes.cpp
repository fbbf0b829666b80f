// test_procedural.cpp — procedural shapes against their analytic volumes.
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace vdbvox;

namespace {

/// A res^3 grid over world [-1,1]^3 (the generate command's domain).
DenseVolume grid(int res)
{
    return DenseVolume(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
}
} // namespace

// Counting voxel centres inside a ball of radius r (in voxels) is a lattice
// point problem: the error grows like the surface, far below r^2.  For r = 40
// the count is within 0.3% of 4/3 pi r^3 (here it is well within 0.1%).
TEST(Procedural, SphereVoxelCountMatchesVolume)
{
    const int res = 100;
    DenseVolume vol = grid(res);
    const double radiusWorld = 0.8; // 40 voxels of size 0.02
    const auto sphere = makeShape("sphere", parseShapeParams("radius=0.8"));
    const GenerateStats s = generateInto(vol, *sphere, Rgba8(255, 0, 0, 255), 2);
    const double r = radiusWorld * res / 2.0;
    const double expected = 4.0 / 3.0 * kPi * r * r * r;
    EXPECT_EQ(s.voxelsSet, vol.activeVoxelCount());
    EXPECT_NEAR(double(vol.activeVoxelCount()), expected, 0.003 * expected);
    // The bounds are the ball's: 40 voxels either side of the centre (50).
    EXPECT_EQ(vol.bounds(), CoordBBox(Coord(10, 10, 10), Coord(89, 89, 89)));
}

TEST(Procedural, TorusAndBoxVoxelCountsMatchVolumes)
{
    const int res = 128;
    {
        DenseVolume vol = grid(res);
        generateInto(vol, *makeShape("torus", parseShapeParams("major=0.6,minor=0.25")), Rgba8(1, 2, 3, 255));
        const double R = 0.6 * res / 2, rr = 0.25 * res / 2;
        const double expected = 2.0 * kPi * kPi * R * rr * rr;
        EXPECT_NEAR(double(vol.activeVoxelCount()), expected, 0.005 * expected);
    }
    {
        DenseVolume vol = grid(res);
        // Half sizes on voxel boundaries: exactly 2*h*res/2 voxels per axis.
        generateInto(vol, *makeShape("box", parseShapeParams("half_size=0.5;0.25;0.125")), Rgba8(1, 2, 3, 255));
        EXPECT_EQ(vol.activeVoxelCount(), uint64_t(64 * 32 * 16));
    }
}

TEST(Procedural, ResultDoesNotDependOnThreadCount)
{
    DenseVolume a = grid(64), b = grid(64);
    const auto torus = makeShape("torus", {});
    generateInto(a, *torus, Rgba8(9, 9, 9, 255), 1);
    generateInto(b, *torus, Rgba8(9, 9, 9, 255), 2);
    ASSERT_EQ(a.activeVoxelCount(), b.activeVoxelCount());
    a.forEachActive([&](const Coord& c, Rgba8 v) { ASSERT_EQ(b.getVoxel(c), v); });
}

TEST(Procedural, UnknownShapesAndParametersListTheValidOnes)
{
    try {
        makeShape("teapot", {});
        FAIL();
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("sphere, box, torus"), std::string::npos) << e.what();
    }
    try {
        makeShape("sphere", parseShapeParams("radius=0.5,height=2"));
        FAIL();
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("valid: center, radius"), std::string::npos) << e.what();
    }
    EXPECT_THROW(makeShape("sphere", parseShapeParams("radius=-1")), UsageError);
    EXPECT_THROW(makeShape("sphere", parseShapeParams("center=1;2")), UsageError);
    EXPECT_THROW(parseShapeParams("radius=abc"), UsageError);
    EXPECT_THROW(parseShapeParams("radius"), UsageError);
}

TEST(Procedural, ShapeOutsideTheGridSetsNothing)
{
    DenseVolume vol = grid(32);
    const GenerateStats s =
        generateInto(vol, *makeShape("sphere", parseShapeParams("center=5;5;5,radius=0.5")), Rgba8(1, 1, 1, 255));
    EXPECT_EQ(s.voxelsSet, 0u);
    EXPECT_EQ(vol.activeVoxelCount(), 0u);
    EXPECT_TRUE(vol.bounds().empty());
}

TEST(Procedural, CylinderVolume)
{
    const int res = 128;
    DenseVolume vol = grid(res);
    generateInto(vol, *makeShape("cylinder", parseShapeParams("radius=0.5,half_height=0.75")), Rgba8(1, 2, 3, 255));
    const double r = 0.5 * res / 2, h = 1.5 * res / 2; // 32 voxels radius, 96 tall (on voxel boundaries)
    const double expected = kPi * r * r * h;
    EXPECT_NEAR(double(vol.activeVoxelCount()), expected, 0.005 * expected);
}

// 27^3 voxels over the sponge's cube: each voxel is one cell of level 3, and
// exactly 20^3 of them remain.
TEST(Procedural, MengerSpongeCountsTwentyPerLevel)
{
    DenseVolume vol = grid(27);
    generateInto(vol, *makeShape("menger", parseShapeParams("half_size=1,iterations=3")), Rgba8(1, 2, 3, 255));
    EXPECT_EQ(vol.activeVoxelCount(), 8000u);
}

// Each voxel is inside with probability p, independently: the count of n
// voxels is binomial, and 5 standard deviations bound it for any seed.
TEST(Procedural, ScatterFillFractionWithinAConfidenceBound)
{
    const int res = 64;
    for (double fill : {0.05, 0.5}) {
        DenseVolume vol = grid(res);
        generateInto(vol, *makeShape("scatter", parseShapeParams("fill=" + std::to_string(fill) + ",seed=7")),
                     Rgba8(1, 2, 3, 255));
        const double n = double(res) * res * res, mean = n * fill, sd = std::sqrt(n * fill * (1 - fill));
        EXPECT_NEAR(double(vol.activeVoxelCount()), mean, 5 * sd) << "fill " << fill;
    }
    DenseVolume a = grid(32), b = grid(32);
    generateInto(a, *makeShape("scatter", parseShapeParams("seed=1")), Rgba8(1, 2, 3, 255));
    generateInto(b, *makeShape("scatter", parseShapeParams("seed=2")), Rgba8(1, 2, 3, 255));
    size_t same = 0;
    a.forEachActive([&](const Coord& c, Rgba8) { same += b.getVoxel(c).isEmpty() ? 0 : 1; });
    EXPECT_LT(same, a.activeVoxelCount() / 2) << "different seeds give different voxels";
}

TEST(Procedural, GyroidHeightfieldAndNoiseAreNonTrivialAndValidated)
{
    for (const char* shape : {"gyroid", "heightfield", "noise"}) {
        DenseVolume vol = grid(48);
        generateInto(vol, *makeShape(shape, {}), Rgba8(1, 2, 3, 255));
        const double fraction = double(vol.activeVoxelCount()) / (48.0 * 48 * 48);
        EXPECT_GT(fraction, 0.02) << shape;
        EXPECT_LT(fraction, 0.9) << shape;
    }
    // The height field lies below its surface: the bottom row is full, the top empty.
    DenseVolume h = grid(32);
    generateInto(h, *makeShape("heightfield", {}), Rgba8(1, 2, 3, 255));
    EXPECT_FALSE(h.getVoxel(Coord(5, 0, 7)).isEmpty());
    EXPECT_TRUE(h.getVoxel(Coord(5, 31, 7)).isEmpty());
    EXPECT_THROW(makeShape("scatter", parseShapeParams("fill=2")), UsageError);
    EXPECT_THROW(makeShape("noise", parseShapeParams("octaves=40")), UsageError);
}
