// embree_renderer.cpp — Embree 3 scene and first-hit shading (host).
#include "vdbvox/embree_renderer.h"

#include "vdbvox/error.h"
#include "vdbvox/stopwatch.h"
#include "vdbvox/system.h"

#include <embree3/rtcore.h>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cfloat>
#include <cmath>

namespace vdbvox {

struct EmbreeRenderer::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<Vec3> albedo; ///< per triangle (material, else mean vertex colour, else default)
    double buildMs = 0.0;
};

EmbreeRenderer::EmbreeRenderer(const Mesh& mesh) : mImpl(std::make_unique<Impl>())
{
    const Stopwatch sw;
    Impl& m = *mImpl;
    m.device = rtcNewDevice(nullptr);
    VDBVOX_CHECK(m.device, "Embree could not create a device (error ", int(rtcGetDeviceError(nullptr)), ")");
    m.scene = rtcNewScene(m.device);
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.positions.size()));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), mesh.triangles.size()));
    VDBVOX_CHECK(v && idx, "Embree could not allocate the mesh buffers");
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        v[3 * i] = float(mesh.positions[i].x);
        v[3 * i + 1] = float(mesh.positions[i].y);
        v[3 * i + 2] = float(mesh.positions[i].z);
    }
    const bool vertexColours = mesh.vertexColours.size() == mesh.positions.size() && !mesh.vertexColours.empty();
    m.albedo.resize(mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) idx[3 * t + size_t(k)] = mesh.triangles[t][size_t(k)];
        const int32_t mat = mesh.triangleMaterial.empty() ? -1 : mesh.triangleMaterial[t];
        Rgba8 c = kDefaultMeshColour;
        if (mat >= 0) c = mesh.materials[size_t(mat)].diffuse;
        Vec3 a(c.rf(), c.gf(), c.bf());
        if (mat < 0 && vertexColours) {
            a = Vec3(0.0f);
            for (int k = 0; k < 3; ++k) {
                const Rgba8 vc = mesh.vertexColours[mesh.triangles[t][size_t(k)]];
                a += Vec3(vc.rf(), vc.gf(), vc.bf()) / 3.0f;
            }
        }
        m.albedo[t] = a;
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(m.scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(m.scene);
    const RTCError err = rtcGetDeviceError(m.device);
    VDBVOX_CHECK(err == RTC_ERROR_NONE, "Embree failed to build the scene (error ", int(err), ")");
    m.buildMs = sw.milliseconds();
}

EmbreeRenderer::~EmbreeRenderer()
{
    if (mImpl->scene) rtcReleaseScene(mImpl->scene);
    if (mImpl->device) rtcReleaseDevice(mImpl->device);
}

double EmbreeRenderer::buildMilliseconds() const { return mImpl->buildMs; }

RenderResult EmbreeRenderer::render(const RenderSettings& settings) const
{
    VDBVOX_CHECK(settings.mode == RenderMode::First, "the mesh backend renders first hits only (got mode '",
                 renderModeName(settings.mode), "')");
    const Camera& cam = settings.camera;
    const RayGenerator gen = cam.rayGenerator();
    const int w = cam.width(), h = cam.height();
    RenderResult out;
    out.image = Image(w, h, settings.background);
    out.rays = uint64_t(w) * uint64_t(h);
    out.threads = settings.threads > 0 ? settings.threads : hardwareThreads();
    out.device = "cpu (embree rtcIntersect1)";
    const Impl& m = *mImpl;
    tbb::task_arena arena(out.threads);
    const Stopwatch sw;
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range2d<int>(0, h, 16, 0, w, 16), [&](const tbb::blocked_range2d<int>& r) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            for (int y = r.rows().begin(); y != r.rows().end(); ++y)
                for (int x = r.cols().begin(); x != r.cols().end(); ++x) {
                    const Ray ray = gen.ray(x, y);
                    RTCRayHit rh{};
                    rh.ray.org_x = ray.origin.x;
                    rh.ray.org_y = ray.origin.y;
                    rh.ray.org_z = ray.origin.z;
                    rh.ray.dir_x = ray.dir.x;
                    rh.ray.dir_y = ray.dir.y;
                    rh.ray.dir_z = ray.dir.z;
                    rh.ray.tnear = 0.0f;
                    rh.ray.tfar = FLT_MAX;
                    rh.ray.mask = 0xffffffffu;
                    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                    rtcIntersect1(m.scene, &ctx, &rh);
                    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
                    // Face normal facing the viewer: the polygon counterpart of
                    // the voxel's entered face.
                    Vec3 n = glm::normalize(Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
                    if (glm::dot(n, ray.dir) > 0.0f) n = -n;
                    const Vec3 p = ray.at(rh.ray.tfar);
                    Vec3 light = settings.ambient;
                    for (const PointLight& L : settings.lights) {
                        Vec3 toLight = L.position - p;
                        const float dist = glm::length(toLight);
                        if (dist <= 0.0f) continue;
                        toLight /= dist;
                        const float ndotl = glm::dot(n, toLight);
                        const float falloff = L.falloff(dist);
                        if (ndotl <= 0.0f || falloff <= 0.0f) continue;
                        if (settings.shadows) {
                            RTCRay sr{};
                            const Vec3 o = p + n * (1e-4f * std::max(1.0f, glm::length(p)));
                            sr.org_x = o.x;
                            sr.org_y = o.y;
                            sr.org_z = o.z;
                            sr.dir_x = toLight.x;
                            sr.dir_y = toLight.y;
                            sr.dir_z = toLight.z;
                            sr.tnear = 0.0f;
                            sr.tfar = dist;
                            sr.mask = 0xffffffffu;
                            rtcOccluded1(m.scene, &ctx, &sr);
                            if (sr.tfar < 0.0f) continue; // Embree marks an occluded ray with tfar = -inf
                        }
                        light += L.colour * (L.intensity * falloff * ndotl);
                    }
                    out.image.at(x, y) = Vec4(m.albedo[rh.hit.primID] * light, 1.0f);
                }
        });
    });
    out.renderMilliseconds = sw.milliseconds();
    return out;
}

} // namespace vdbvox
