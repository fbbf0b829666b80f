// frame_params.cpp — world-space settings to an index-space frame (host).
#include "vdbvox/render/frame_params.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/transform.h"

#include <cmath>

namespace vdbvox {

FrameParams makeFrameParams(const RenderSettings& settings, const Transform& xform)
{
    const Camera& cam = settings.camera;
    VDBVOX_CHECK(cam.width() > 0 && cam.height() > 0, "image size must be positive, got ", cam.width(), "x",
                 cam.height());
    VDBVOX_CHECK(settings.lights.size() <= size_t(kMaxLights), settings.lights.size(), " lights given, but at most ",
                 kMaxLights, " are supported");
    VDBVOX_CHECK(settings.opacityThreshold > 0.0f && settings.opacityThreshold <= 1.0f,
                 "opacity threshold must be in (0, 1], got ", settings.opacityThreshold);
    FrameParams fp;
    fp.rays = cam.rayGenerator(xform);
    // The kernels work in float index space: a camera (or a volume placement
    // from a file) whose index-space coordinates overflow would make every ray
    // NaN.  Refuse it here, once, rather than in the per-step loop.
    auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    VDBVOX_CHECK(finite(fp.rays.origin) && finite(fp.rays.corner) && finite(fp.rays.du) && finite(fp.rays.dv) &&
                     finite(fp.rays.forward) && glm::length(fp.rays.corner) > 0.0f,
                 "the camera cannot be expressed in the volume's index space (voxel size ", xform.voxelSize(),
                 ", origin ", xform.origin().x, ",", xform.origin().y, ",", xform.origin().z,
                 "): its coordinates overflow; the file's placement is unusable or the camera is too far away");
    // Nor may the eye be so far off that a float ray's points round by half
    // a voxel (2^22: a 24-bit mantissa): the walks then lose the voxels
    // themselves and the image breaks into holes and bands (the bunny at
    // 512^3 from 4e6 voxels off shows the first, from 1.6e7 the second).
    constexpr double kFarthestEye = double(1 << 22);
    const double eyeVoxels = glm::length(DVec3(fp.rays.origin));
    VDBVOX_CHECK(eyeVoxels <= kFarthestEye, "the camera is ", int64_t(eyeVoxels),
                 " voxels from the volume's index origin, beyond the 4194304 (2^22) that the renderer's 32-bit "
                 "rays resolve to a voxel: move it closer and widen the field of view (--fov) to frame the same view");
    fp.width = cam.width();
    fp.height = cam.height();
    fp.mode = settings.mode;
    fp.shadows = settings.shadows;
    fp.gradientNormals = settings.gradientNormals;
    fp.normals = settings.storedNormals;
    VDBVOX_CHECK(settings.shadowBlock == 1 || settings.shadowBlock == 2 || settings.shadowBlock == 4,
                 "the shadow block must be 1, 2 or 4 voxels, got ", settings.shadowBlock);
    fp.shadowBlock = settings.shadowBlock;
    fp.ambient = settings.ambient;
    fp.background = settings.background;
    fp.opacityThreshold = settings.opacityThreshold;
    fp.lightCount = int32_t(settings.lights.size());
    const float toIndex = float(1.0 / xform.voxelSize());
    for (size_t i = 0; i < settings.lights.size(); ++i) {
        PointLight l = settings.lights[i];
        l.position = Vec3(xform.worldToIndex(DVec3(l.position)));
        l.radius *= toIndex;
        VDBVOX_CHECK(finite(l.position) && std::isfinite(l.radius), "light ", i + 1,
                     " cannot be expressed in the volume's index space (its coordinates overflow)");
        fp.lights[i] = l;
    }
    return fp;
}

} // namespace vdbvox
