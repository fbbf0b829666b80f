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
