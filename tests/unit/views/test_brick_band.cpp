// test_brick_band.cpp — bandInterval() (views/brick_band.h): the interval it
// gives a ray holds every point at which the ray lies in the brick's band,
// and its ends lie on the band's planes (up to the margin it states) — so a
// walk skipping outside it loses no voxel and skips all it can.
#include "vdbvox/views/brick_band.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace vdbvox;

namespace {

/// u . (x - c) at parameter t, c the brick's middle (corner + 4), in double.
double bandCoordinate(const BrickBand& b, const int32_t corner[3], const float o[3], const float d[3], double t)
{
    double s = 0.0;
    for (int a = 0; a < 3; ++a) s += double(b.u[a]) * (double(o[a]) + t * double(d[a]) - (corner[a] + 4.0));
    return s;
}

/// A band of a random unit normal through a random offset, of a random
/// thickness (from a contour's 0.05 voxels to most of the brick).
BrickBand randomBand(std::mt19937& rng)
{
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    for (;;) {
        float u[3] = {unit(rng), unit(rng), unit(rng)};
        const float len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        if (len < 1e-2f) continue;
        const float mid = 4.0f * unit(rng), half = 0.025f + 2.5f * std::fabs(unit(rng));
        return BrickBand{{u[0] / len, u[1] / len, u[2] / len}, mid - half, mid + half};
    }
}

} // namespace

TEST(BrickBand, IntervalHoldsEveryPointInTheBandAndEndsOnItsPlanes)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const int32_t corner[3] = {-24, 16, 40};
    size_t through = 0, parallelInside = 0, parallelOutside = 0;
    for (int i = 0; i < 20000; ++i) {
        BrickBand b = randomBand(rng);
        // From around the brick to a point in it; some rays along an axis.
        float o[3], to[3], d[3];
        for (int a = 0; a < 3; ++a) {
            o[a] = float(corner[a]) - 12.0f + 32.0f * unit(rng);
            to[a] = float(corner[a]) + 8.0f * unit(rng);
        }
        if (i % 5 == 0) to[i % 3] = o[i % 3], to[(i + 1) % 3] = o[(i + 1) % 3];
        float len = 0.0f;
        for (int a = 0; a < 3; ++a) len += (to[a] - o[a]) * (to[a] - o[a]);
        len = std::sqrt(len);
        if (len < 1e-3f) continue;
        for (int a = 0; a < 3; ++a) d[a] = (to[a] - o[a]) / len;
        // A band parallel to an axis ray: the normal across it.
        if (i % 10 == 0) {
            const int a = i % 3, e = (a + 1) % 3;
            b.u[a] = 0.0f;
            b.u[(a + 2) % 3] = 0.0f;
            b.u[e] = 1.0f;
        }
        const float tEnd = 60.0f;
        float t0 = 0.0f, t1 = 0.0f;
        const bool meets = bandInterval(b, corner, o, d, tEnd, t0, t1);
        const double sd = double(b.u[0]) * d[0] + double(b.u[1]) * d[1] + double(b.u[2]) * d[2];
        if (std::fabs(sd) < 1e-20) {
            // Parallel: in the band everywhere or nowhere.
            const double s = bandCoordinate(b, corner, o, d, 0.0);
            const bool inside = s >= b.lo && s <= b.hi;
            if (inside) {
                ++parallelInside;
                ASSERT_TRUE(meets) << "ray " << i;
                EXPECT_EQ(t0, -FLT_MAX);
                EXPECT_EQ(t1, FLT_MAX);
            } else if (s < b.lo - 0.02 || s > b.hi + 0.02) {
                ++parallelOutside;
                EXPECT_FALSE(meets) << "ray " << i << " runs beside the band";
            }
            continue;
        }
        ASSERT_TRUE(meets) << "ray " << i << " crosses the band's planes";
        ASSERT_LE(t0, t1);
        ++through;
        // Every sample inside the band lies in [t0, t1].
        for (int s = 0; s <= 2000; ++s) {
            const double ts = tEnd * (double(s) / 1000.0 - 1.0);
            const double c = bandCoordinate(b, corner, o, d, ts);
            if (c < b.lo || c > b.hi) continue;
            ASSERT_GE(ts, t0) << "ray " << i;
            ASSERT_LE(ts, t1) << "ray " << i;
        }
        // The ends lie on the planes lo and hi, grown by the margin
        // (0.01 + 1e-6 of the magnitudes) and the test's rounding.
        const double c0 = bandCoordinate(b, corner, o, d, t0), c1 = bandCoordinate(b, corner, o, d, t1);
        const double lo = std::min(c0, c1), hi = std::max(c0, c1);
        EXPECT_NEAR(lo, b.lo - 0.01, 2e-3) << "ray " << i;
        EXPECT_NEAR(hi, b.hi + 0.01, 2e-3) << "ray " << i;
    }
    EXPECT_GT(through, 15000u);
    EXPECT_GT(parallelInside, 50u) << "some axis rays run inside a band parallel to them";
    EXPECT_GT(parallelOutside, 50u) << "and some beside it";
}
