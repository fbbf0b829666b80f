// render/accel/src/brick_normals.cpp — a grid brick's band (views/brick_band.h)
// from its normal brick's.
//
// Runs on: host, while BrickNormals::build fills its table.
#include "vdbvox/render/accel/brick_normals.h"

#include <algorithm>
#include <cmath>

namespace vdbvox {

BrickBand gridBrickBand(const BrickBand& own, const NormalBrick& brick, const uint64_t occupied[8])
{
    if (!own.enabled()) return BrickBand::none();
    // The grid's voxels without a normal are taken wherever a ray meets
    // them: their whole cubes join the band.
    double lo = own.lo, hi = own.hi;
    const double uL1 = std::fabs(double(own.u[0])) + std::fabs(double(own.u[1])) + std::fabs(double(own.u[2]));
    for (int z = 0; z < 8; ++z)
        for (uint64_t bits = occupied[z] & ~brick.mask[z]; bits; bits &= bits - 1) {
            const int b = __builtin_ctzll(bits);
            const double offset =
                double(own.u[0]) * ((b & 7) - 3.5) + double(own.u[1]) * ((b >> 3) - 3.5) + double(own.u[2]) * (z - 3.5);
            lo = std::min(lo, offset - 0.5 * uL1);
            hi = std::max(hi, offset + 0.5 * uL1);
        }
    if (hi - lo > BrickNormals::kMaxBandWidth) return BrickBand::none();
    BrickBand band = own;
    setBandRange(band, lo, hi);
    return band;
}

} // namespace vdbvox
