// test_golden.cpp — small reference images of our own scenes (tests/data/golden/*.exr:
// float, so partly transparent pixels keep their colour exactly, unlike 8-bit PNG),
// one per compositing mode and shading option, rendered through every backend.
//
// A change that moves pixels fails here with the count and the worst channel
// difference.  Tolerance: each 8-bit channel within 2 levels on 99.5% of the
// pixels (compilers may contract floating-point expressions differently: the
// GCC release and clang sanitizer builds both run this) and PSNR >= 40 dB.
// After an intended change, regenerate: VDBVOX_UPDATE_GOLDEN=1 vdbvox_unit_tests
// --gtest_filter='Golden*', look at the images, and commit them.
#include "test_util.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/image/compare.h"
#include "vdbvox/image/image.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/procedural/generate.h"

#include <cmath>
#include <cstdlib>

using namespace vdbvox;

namespace {

struct GoldenCase {
    const char* name;
    RenderMode mode;
    bool shadows;
    bool gradient;
};

const GoldenCase kCases[] = {
    {"first_lit", RenderMode::First, false, false},     {"first_shadows", RenderMode::First, true, false},
    {"first_gradient", RenderMode::First, false, true}, {"accumulate_shadows", RenderMode::Accumulate, true, false},
    {"average", RenderMode::Average, false, false},     {"mip", RenderMode::Max, false, false},
};

/// A torus over a floor with a half-transparent ball: every mode has something to show.
std::unique_ptr<Volume> scene(const std::string& backend)
{
    auto v = BackendRegistry::global().require(backend).create(CoordBBox::fromDim(48, 48, 48),
                                                               Transform(2.0 / 48, DVec3(-1.0)));
    Colouring c;
    generateInto(*v, *parseShapeSpecs({"box:center=0;-0.8;0,half_size=0.95;0.06;0.95,color=90;110;140",
                                       "torus:major=0.5,minor=0.18,palette=heat,by=x",
                                       "sphere:center=0;0.35;0.1,radius=0.3,color=60;200;120;110"},
                                      c));
    return v;
}

RenderSettings settings(const GoldenCase& g)
{
    RenderSettings s;
    s.camera = autoFrameCamera({DVec3(-1.0), DVec3(1.0)}, 96, 72, 45.0);
    s.lights = {PointLight{Vec3(1.5f, 2.5f, 1.2f), Vec3(1.0f), 1.2f, 0.0f}};
    s.mode = g.mode;
    s.shadows = g.shadows;
    s.gradientNormals = g.gradient;
    s.threads = 2;
    return s;
}

std::string goldenPath(const GoldenCase& g)
{
    return std::string(VDBVOX_TEST_DATA_DIR) + "/golden/" + g.name + ".exr";
}

class Golden : public ::testing::TestWithParam<std::tuple<GoldenCase, std::string>> {};

} // namespace

TEST_P(Golden, MatchesTheReferenceImage)
{
    const auto& [g, backend] = GetParam();
    const Image image = CpuRenderer().render(scene(backend)->view(), scene(backend)->transform(), settings(g)).image;
    const char* update = std::getenv("VDBVOX_UPDATE_GOLDEN");
    if (update && std::string(update) == "1" && backend == "dense") {
        image.write(goldenPath(g));
        GTEST_SKIP() << "wrote " << goldenPath(g);
    }
    const Image golden = Image::read(goldenPath(g));
    ASSERT_EQ(golden.width(), image.width());
    ASSERT_EQ(golden.height(), image.height());
    size_t covered = 0;
    for (const Vec4& p : golden.pixels()) covered += p.w > 0.0f ? 1 : 0;
    ASSERT_GT(covered, golden.pixels().size() / 10) << "a golden image must show the scene, not background";
    const ImageDifference d = compareImages(image, golden, /*tolerance=*/2);
    EXPECT_LE(double(d.pixelsBeyondTolerance), 0.005 * double(image.pixels().size()))
        << g.name << " / " << backend << ": " << d.pixelsBeyondTolerance << " pixels off by more than 2 levels (worst "
        << d.largestDifference << ")";
    EXPECT_GE(d.psnr, 40.0) << g.name << " / " << backend;
}

INSTANTIATE_TEST_SUITE_P(ModesAndBackends, Golden,
                         ::testing::Combine(::testing::ValuesIn(kCases), ::testing::Values("dense", "octree", "vdb")),
                         [](const ::testing::TestParamInfo<std::tuple<GoldenCase, std::string>>& p) {
                             return std::string(std::get<0>(p.param).name) + "_" + std::get<1>(p.param);
                         });
