// transform.cpp — construction helpers of Transform (host).
#include "vdbvox/base/transform.h"
#include "vdbvox/base/error.h"

#include <algorithm>

namespace vdbvox {

Transform Transform::fitting(const DVec3& lo, const DVec3& hi, int res)
{
    VDBVOX_CHECK(res > 0, "resolution must be positive, got ", res);
    const DVec3 size = hi - lo;
    const double longest = std::max({size.x, size.y, size.z});
    VDBVOX_CHECK(longest > 0.0, "cannot fit a grid to an empty box");
    const double voxel = longest / res;
    // Centre the shorter axes inside the res^3 cube.
    const DVec3 centre = (lo + hi) * 0.5;
    const DVec3 origin = centre - DVec3(voxel * res * 0.5);
    return Transform(voxel, origin);
}

} // namespace vdbvox
