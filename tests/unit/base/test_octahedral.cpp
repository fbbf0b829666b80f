// test_octahedral.cpp — the 16-bit normal encoding keeps its stated error.
#include "vdbvox/base/octahedral.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace vdbvox;

namespace {

double angleDegrees(const Vec3& a, const Vec3& b)
{
    const double c = std::max(-1.0, std::min(1.0, double(glm::dot(a, b)) / (glm::length(a) * glm::length(b))));
    return std::acos(c) * 180.0 / kPi;
}

} // namespace

TEST(Octahedral, EveryDirectionDecodesWithinTheStatedError)
{
    std::mt19937 rng(7);
    std::normal_distribution<float> g;
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
        const Vec3 n = glm::normalize(Vec3(g(rng), g(rng), g(rng)));
        worst = std::max(worst, angleDegrees(n, decodeOctahedral(encodeOctahedral(n))));
    }
    RecordProperty("max_error_degrees", std::to_string(worst));
    EXPECT_LE(worst, kOctahedralMaxErrorDegrees);
    EXPECT_GT(worst, 0.3) << "8 bits per coordinate cannot be this exact: is the encoding still 16-bit?";
}

TEST(Octahedral, AxesAndDiagonalsAndBothHemispheres)
{
    for (const Vec3 n : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)})
        EXPECT_LT(angleDegrees(n, decodeOctahedral(encodeOctahedral(n))), 1e-3) << n.x << "," << n.y << "," << n.z;
    for (const Vec3 n : {Vec3(1, 1, -1), Vec3(-1, 2, -3), Vec3(0.2f, -0.1f, -5)})
        EXPECT_LT(angleDegrees(n, decodeOctahedral(encodeOctahedral(n))), kOctahedralMaxErrorDegrees);
    // Any length; a zero or non-finite vector is +z, not NaN.
    EXPECT_EQ(encodeOctahedral(Vec3(0, 0, 7)), encodeOctahedral(Vec3(0, 0, 1)));
    EXPECT_LT(angleDegrees(decodeOctahedral(encodeOctahedral(Vec3(0.0f))), Vec3(0, 0, 1)), 1e-3);
    EXPECT_LT(angleDegrees(decodeOctahedral(encodeOctahedral(Vec3(NAN, 0, 0))), Vec3(0, 0, 1)), 1e-3);
    // Every one of the 65536 codes decodes to a unit vector, and encoding
    // that vector gives a code that decodes to it exactly — so float normals written out (the
    // .vdb `normal` grid) read back to the same bits.
    int roundTrips = 0;
    for (uint32_t code = 0; code < 65536; ++code) {
        const Vec3 d = decodeOctahedral(uint16_t(code));
        ASSERT_NEAR(glm::length(d), 1.0f, 1e-5f) << code;
        const uint16_t again = encodeOctahedral(d);
        ASSERT_EQ(encodeOctahedral(decodeOctahedral(again)), again) << code;
        ASSERT_EQ(decodeOctahedral(again), d) << code;
        roundTrips += again == code ? 1 : 0;
    }
    // Duplicates: the 511 codes with a -128 byte (never written; read as -127)
    // and the ~500 folded-corner codes whose other sign decodes the same.
    EXPECT_GE(roundTrips, 64500) << "only -128 bytes and the folded corners may be duplicates";
}
