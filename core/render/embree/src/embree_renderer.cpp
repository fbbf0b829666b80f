// embree_renderer.cpp — Embree 3 scene and first-hit shading (host).
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/render/supersample.h"

#include "vdbvox/base/error.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/base/system.h"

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

double EmbreeRenderer::buildMilliseconds() const
{
    return mImpl->buildMs;
}

const char* embreeApiName(EmbreeApi api)
{
    return api == EmbreeApi::Packet16 ? "embree rtcIntersect16 coherent" : "embree rtcIntersect1";
}

namespace {

/// Lambert + ambient at a hit, with the shadow test supplied by the caller
/// (single rays or a packet's precomputed answers).
template <class Occluded>
Vec3 shadeHit(const RenderSettings& settings, const Vec3& p, const Vec3& n, const Vec3& albedo, Occluded&& occluded)
{
    Vec3 light = settings.ambient;
    for (size_t li = 0; li < settings.lights.size(); ++li) {
        const PointLight& L = settings.lights[li];
        Vec3 toLight;
        float dist = 0.0f;
        const float weight = L.lambert(p, n, toLight, dist);
        if (weight <= 0.0f) continue;
        if (settings.shadows && occluded(li, toLight, dist)) continue;
        light += L.colour * weight;
    }
    return albedo * light;
}

/// The shadow ray's origin: nudged off the surface along the normal.
Vec3 shadowOrigin(const Vec3& p, const Vec3& n)
{
    return p + n * (1e-4f * std::max(1.0f, glm::length(p)));
}

} // namespace

RenderResult EmbreeRenderer::render(const RenderSettings& settings, EmbreeApi api) const
{
    // Anti-aliasing takes the voxel renderers' samples (supersample.h): the frame k times larger.
    if (settings.samplesPerPixel != 1)
        return renderWithSamples(settings, [&](const RenderSettings& s) { return render(s, api); });
    VDBVOX_CHECK(settings.mode == RenderMode::First, "the mesh backend renders first hits only (got mode '",
                 renderModeName(settings.mode), "')");
    VDBVOX_CHECK(settings.lights.size() <= size_t(kMaxLights), settings.lights.size(), " lights given, but at most ",
                 kMaxLights, " are supported");
    const Camera& cam = settings.camera;
    const RayGenerator gen = cam.rayGenerator();
    const int w = cam.width(), h = cam.height();
    RenderResult out;
    out.image = Image(w, h, settings.background);
    out.rays = uint64_t(w) * uint64_t(h);
    out.threads = settings.threads > 0 ? settings.threads : hardwareThreads();
    out.device = std::string("cpu (") + embreeApiName(api) + ")";
    const Impl& m = *mImpl;
    tbb::task_arena arena(out.threads);
    const Stopwatch sw;

    auto singleRays = [&](const tbb::blocked_range2d<int>& r) {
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
                const Vec3 c =
                    shadeHit(settings, p, n, m.albedo[rh.hit.primID], [&](size_t, const Vec3& dir, float dist) {
                        RTCRay sr{};
                        const Vec3 o = shadowOrigin(p, n);
                        sr.org_x = o.x;
                        sr.org_y = o.y;
                        sr.org_z = o.z;
                        sr.dir_x = dir.x;
                        sr.dir_y = dir.y;
                        sr.dir_z = dir.z;
                        sr.tnear = 0.0f;
                        sr.tfar = dist;
                        sr.mask = 0xffffffffu;
                        rtcOccluded1(m.scene, &ctx, &sr);
                        return sr.tfar < 0.0f; // Embree marks an occluded ray with tfar = -inf
                    });
                out.image.at(x, y) = Vec4(c, 1.0f);
            }
    };

    // 4x4 pixel packets (16 lanes), traced with the coherent flag; the shadow
    // rays of a packet go out as one packet per light.
    auto packets = [&](const tbb::blocked_range2d<int>& r) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        for (int y0 = r.rows().begin(); y0 < r.rows().end(); y0 += 4)
            for (int x0 = r.cols().begin(); x0 < r.cols().end(); x0 += 4) {
                alignas(64) int valid[16];
                alignas(64) RTCRayHit16 rh;
                Ray rays[16];
                for (int i = 0; i < 16; ++i) {
                    const int x = x0 + (i & 3), y = y0 + (i >> 2);
                    valid[i] = x < r.cols().end() && y < r.rows().end() ? -1 : 0;
                    rays[i] = gen.ray(std::min(x, w - 1), std::min(y, h - 1));
                    rh.ray.org_x[i] = rays[i].origin.x;
                    rh.ray.org_y[i] = rays[i].origin.y;
                    rh.ray.org_z[i] = rays[i].origin.z;
                    rh.ray.dir_x[i] = rays[i].dir.x;
                    rh.ray.dir_y[i] = rays[i].dir.y;
                    rh.ray.dir_z[i] = rays[i].dir.z;
                    rh.ray.tnear[i] = 0.0f;
                    rh.ray.tfar[i] = FLT_MAX;
                    rh.ray.mask[i] = 0xffffffffu;
                    rh.ray.time[i] = 0.0f;
                    rh.ray.flags[i] = 0;
                    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                }
                rtcIntersect16(valid, m.scene, &ctx, &rh);
                Vec3 p[16], n[16];
                bool hit[16];
                for (int i = 0; i < 16; ++i) {
                    hit[i] = valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
                    if (!hit[i]) continue;
                    n[i] = glm::normalize(Vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]));
                    if (glm::dot(n[i], rays[i].dir) > 0.0f) n[i] = -n[i];
                    p[i] = rays[i].at(rh.ray.tfar[i]);
                }
                // Shadow answers per light and lane, traced before shading.
                bool blocked[kMaxLights][16] = {};
                if (settings.shadows)
                    for (size_t li = 0; li < settings.lights.size(); ++li) {
                        alignas(64) int svalid[16];
                        alignas(64) RTCRay16 sr;
                        bool any = false;
                        for (int i = 0; i < 16; ++i) {
                            // Every lane defined, the idle ones too: where Embree has no 16-wide
                            // kernels (AVX2) it splits the packet and checks lanes it then skips.
                            svalid[i] = 0;
                            sr.org_x[i] = sr.org_y[i] = sr.org_z[i] = 0.0f;
                            sr.dir_x[i] = sr.dir_y[i] = 0.0f;
                            sr.dir_z[i] = 1.0f;
                            sr.tnear[i] = sr.tfar[i] = 0.0f;
                            sr.mask[i] = 0xffffffffu;
                            sr.time[i] = 0.0f;
                            sr.flags[i] = 0;
                            if (!hit[i]) continue;
                            Vec3 toLight = settings.lights[li].position - p[i];
                            const float dist = glm::length(toLight);
                            if (dist <= 0.0f || glm::dot(n[i], toLight) <= 0.0f) continue;
                            toLight /= dist;
                            const Vec3 o = shadowOrigin(p[i], n[i]);
                            sr.org_x[i] = o.x;
                            sr.org_y[i] = o.y;
                            sr.org_z[i] = o.z;
                            sr.dir_x[i] = toLight.x;
                            sr.dir_y[i] = toLight.y;
                            sr.dir_z[i] = toLight.z;
                            sr.tnear[i] = 0.0f;
                            sr.tfar[i] = dist;
                            sr.mask[i] = 0xffffffffu;
                            sr.time[i] = 0.0f;
                            sr.flags[i] = 0;
                            svalid[i] = -1;
                            any = true;
                        }
                        if (!any) continue;
                        RTCIntersectContext sctx;
                        rtcInitIntersectContext(&sctx); // shadow rays scatter: not coherent
                        rtcOccluded16(svalid, m.scene, &sctx, &sr);
                        for (int i = 0; i < 16; ++i) blocked[li][i] = svalid[i] && sr.tfar[i] < 0.0f;
                    }
                for (int i = 0; i < 16; ++i) {
                    if (!hit[i]) continue;
                    const Vec3 c = shadeHit(settings, p[i], n[i], m.albedo[rh.hit.primID[i]],
                                            [&](size_t li, const Vec3&, float) { return blocked[li][i]; });
                    out.image.at(x0 + (i & 3), y0 + (i >> 2)) = Vec4(c, 1.0f);
                }
            }
    };

    arena.execute([&] {
        // Tiles of 16x16 pixels: whole 4x4 packets except at the image's edge.
        const tbb::blocked_range2d<int> all(0, h, 16, 0, w, 16);
        if (api == EmbreeApi::Packet16) tbb::parallel_for(all, packets, tbb::simple_partitioner());
        else tbb::parallel_for(all, singleRays);
    });
    out.renderMilliseconds = sw.milliseconds();
    return out;
}

} // namespace vdbvox
