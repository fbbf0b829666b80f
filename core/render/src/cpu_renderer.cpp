// cpu_renderer.cpp — the CPU renderer: shadePixel<View> over TBB tiles, with
// each frame's acceleration built first (host).
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/system.h"
#include "vdbvox/render/accel/brick_normals.h"
#include "vdbvox/render/accel/frame_acceleration.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/render/supersample.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

// The packet walk, once per instruction set (packet_march.h says why).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define VDBVOX_HAS_PACKETS 1
#define VDBVOX_PACKET_ISA sse4
#define VDBVOX_PACKET_TARGET
#define VDBVOX_PACKET_AVX2 0
#define VDBVOX_PACKET_AVX512 0
#include "packet_march.h"
#undef VDBVOX_PACKET_ISA
#undef VDBVOX_PACKET_TARGET
#undef VDBVOX_PACKET_AVX2
#define VDBVOX_PACKET_ISA avx2
#define VDBVOX_PACKET_TARGET __attribute__((target("avx2")))
#define VDBVOX_PACKET_AVX2 1
#include "packet_march.h"
#undef VDBVOX_PACKET_ISA
#undef VDBVOX_PACKET_TARGET
#undef VDBVOX_PACKET_AVX2
#undef VDBVOX_PACKET_AVX512
// AVX-512 brings fused multiply-adds, which GCC would contract a * b + c
// into (rounded once, not twice: other floats than the scalar walk's); this
// file is compiled with -ffp-contract=off (core/render/CMakeLists.txt).
#define VDBVOX_PACKET_ISA avx512
#define VDBVOX_PACKET_TARGET __attribute__((target("avx512f,avx512dq,avx512bw,avx512vl")))
#define VDBVOX_PACKET_AVX2 0
#define VDBVOX_PACKET_AVX512 1
#include "packet_march.h"
#undef VDBVOX_PACKET_ISA
#undef VDBVOX_PACKET_TARGET
#undef VDBVOX_PACKET_AVX2
#undef VDBVOX_PACKET_AVX512
#else
#define VDBVOX_HAS_PACKETS 0
#endif

namespace vdbvox {

namespace {

/// The largest per-frame transmittance memo (accumulate with shadows); a
/// volume whose bounds need more renders without it (slower, same image).
constexpr uint64_t kMaxTransmittanceCacheBytes = uint64_t(1) << 30;

struct StepTotals {
    uint64_t sum = 0;
    uint32_t max = 0;
};

/// Whether no ray of the pixels [x0, x1) x [y0, y1) can meet the box [lo, hi]
/// (perspective cameras only).  The rays leave one point with directions in the
/// cone of the four corner pixels' rays; the box misses when all its corners lie
/// outside one side of that cone.  The box is grown by one voxel first, so the
/// answer is conservative against the rounding of the per-ray clip: a culled
/// tile is exactly what its rays would give — background and no steps.
bool tileMissesBox(const RayGenerator& rays, int x0, int y0, int x1, int y1, Vec3 lo, Vec3 hi)
{
    if (rays.orthographic) return false;
    lo -= Vec3(1.0f);
    hi += Vec3(1.0f);
    const Vec3 v[4] = {rays.ray(x0, y0).dir, rays.ray(x1 - 1, y0).dir, rays.ray(x1 - 1, y1 - 1).dir,
                       rays.ray(x0, y1 - 1).dir};
    const Vec3 centre = v[0] + v[1] + v[2] + v[3];
    const Vec3& o = rays.origin;
    for (int i = 0; i < 4; ++i) {
        Vec3 n = glm::cross(v[i], v[(i + 1) & 3]);
        if (glm::dot(n, centre) < 0.0f) n = -n;
        // The box corner farthest along n (inside side): if even it is outside, all are.
        const Vec3 far(n.x >= 0.0f ? hi.x : lo.x, n.y >= 0.0f ? hi.y : lo.y, n.z >= 0.0f ? hi.z : lo.z);
        if (glm::dot(n, far - o) < 0.0f) return true;
    }
    return false;
}

/// Which walk a frame's first-hit rays take (RaySimd, resolved for this CPU).
enum class PacketPath { None, Sse4, Avx2, Avx512 };

PacketPath packetPath(RaySimd simd)
{
    switch (simd) {
    case RaySimd::Off: return PacketPath::None;
    case RaySimd::Sse4:
        if (!VDBVOX_HAS_PACKETS) throw UsageError("--simd sse4: this build has no SIMD lanes (x86-64 only)");
        return PacketPath::Sse4;
    case RaySimd::Avx2:
        if (!VDBVOX_HAS_PACKETS || !cpuHasAvx2())
            throw UsageError("--simd avx2: this CPU (" + cpuModelName() + ") has no AVX2");
        return PacketPath::Avx2;
    case RaySimd::Avx512:
        if (!VDBVOX_HAS_PACKETS || !cpuHasAvx512())
            throw UsageError("--simd avx512: this CPU (" + cpuModelName() +
                             ") lacks AVX-512 (F, DQ, BW and VL are needed)");
        return PacketPath::Avx512;
    case RaySimd::Auto: break;
    }
    // The widest lanes the CPU runs; the x86-64-v2 lanes are slower than
    // single rays (packet_march.h), so without AVX2 the rays go one by one.
    if (!VDBVOX_HAS_PACKETS) return PacketPath::None;
    return cpuHasAvx512() ? PacketPath::Avx512 : cpuHasAvx2() ? PacketPath::Avx2 : PacketPath::None;
}

/// The copy of a lane entry point that `path` (not None) names, given the
/// AVX-512, AVX2 and x86-64-v2 copies.
template <class Entry>
Entry laneCopy(PacketPath path, Entry avx512, Entry avx2, Entry sse4)
{
    return path == PacketPath::Avx512 ? avx512 : path == PacketPath::Avx2 ? avx2 : sse4;
}

/// Renders every tile of `out`, whose image must hold fp.background and whose
/// step image (if kept) zeros: pixels whose rays meet nothing are left so, as
/// the Embree baseline leaves its misses (writing 33 MB of background again
/// at 1080p cost a few per cent of a first-hit frame).
/// `brickNormals`: the table from the grid's bricks to the frame's stored
/// normals and bands (brick_normals.h), where the frame has one.
template <class View>
void renderTiles(const View& view, const FrameParams& frame, const StartDepthMap& starts,
                 const RenderSettings& settings, const BrickNormals& brickNormals, RenderResult& out)
{
    FrameParams fp = frame;
    // First-hit frames through a brick grid walk their rays in packets.
    PacketPath packets = PacketPath::None;
    bool brickWalk = false;
    if constexpr (HasBrickGrid<View>::value) {
        brickWalk = fp.mode == RenderMode::First && view.walksBricks();
        if (brickWalk) packets = packetPath(settings.simd);
    }
    out.traversal = packets == PacketPath::Avx512 ? "packets of 16, avx512"
                    : packets == PacketPath::Avx2 ? "packets of 8, avx2"
                    : packets == PacketPath::Sse4 ? "packets of 4, sse4"
                                                  : "single rays";
    // Stored normals: each brick's band, for every contour walk.
    fp.brickBands = brickWalk ? brickNormals.view().bands : nullptr;
    out.brickNormalBytes = brickNormals.bytes();
    out.brickBands = fp.brickBands ? brickNormals.bandCount() : 0;
    const int tile = std::max(1, settings.tileSize);
    const int tilesX = (fp.width + tile - 1) / tile, tilesY = (fp.height + tile - 1) / tile;
    tbb::combinable<StepTotals> totals;
    uint32_t* stepImage = settings.keepStepImage ? out.steps.data() : nullptr;
    Vec4* pixels = out.image.pixels().data();
    Progress progress("rendering", uint64_t(tilesX) * uint64_t(tilesY));
    // Tiles whose rays all miss the bounds are filled without tracing.
    Vec3 boxLo(1.0f), boxHi(0.0f);
    if (!view.bounds().empty()) indexBoxCorners(view.bounds(), boxLo, boxHi);
    // One task per tile (grain 1): tiles over empty space finish fast, so
    // dynamic scheduling balances the load better than static strips.
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, tilesY, 1, 0, tilesX, 1),
        [&](const tbb::blocked_range2d<int>& r) {
            StepTotals& t = totals.local();
            for (int ty = r.rows().begin(); ty != r.rows().end(); ++ty)
                for (int tx = r.cols().begin(); tx != r.cols().end(); ++tx) {
                    progress.advance();
                    const int x1 = std::min(fp.width, (tx + 1) * tile), y1 = std::min(fp.height, (ty + 1) * tile);
                    const bool nothing = starts.enabled()
                                             ? starts.allEmpty(tx * tile, ty * tile, x1, y1)
                                             : tileMissesBox(fp.rays, tx * tile, ty * tile, x1, y1, boxLo, boxHi);
                    // The image and step image start as the background and 0
                    // (renderFrame), which is what such a tile's rays give.
                    if (boxLo.x <= boxHi.x && nothing) continue;
                    // Where rays may start: per block from the depth map, else
                    // per tile from a beam (frames without a map).
                    uint32_t beamSteps = 0;
                    const float tileStart =
                        starts.enabled() ? 0.0f
                                         : detail::tileMarchStart(view, fp, tx * tile, ty * tile, x1, y1, beamSteps);
                    t.sum += beamSteps;
                    NormalCursor cursor; // the tile's rays meet the same normal bricks
#if VDBVOX_HAS_PACKETS
                    if constexpr (HasBrickGrid<View>::value) {
                        if (packets != PacketPath::None) {
                            auto run = laneCopy(packets, packet::avx512::firstHitTile<View>,
                                                packet::avx2::firstHitTile<View>, packet::sse4::firstHitTile<View>);
                            run(view, fp, starts, tileStart, tx * tile, ty * tile, x1, y1, pixels, stepImage, cursor,
                                brickNormals.view(), t.sum, t.max);
                            continue;
                        }
                    }
#endif
                    for (int y = ty * tile; y < y1; ++y)
                        for (int x = tx * tile; x < x1; ++x) {
                            const size_t i = size_t(y) * size_t(fp.width) + size_t(x);
                            const float start = starts.enabled() ? starts.at(x, y) : tileStart;
                            // No cube's footprint covers the pixel: it keeps the background.
                            if (std::isinf(start)) continue;
                            const PixelResult p = shadePixel(view, fp, x, y, start,
                                                             starts.enabled() ? starts.farAt(x, y) : FLT_MAX, &cursor);
                            pixels[i] = p.colour;
                            if (stepImage) stepImage[i] = p.steps;
                            t.sum += p.steps;
                            t.max = std::max(t.max, p.steps);
                        }
                }
        },
        tbb::simple_partitioner());
    progress.finish();
    totals.combine_each([&](const StepTotals& t) {
        out.totalSteps += t.sum;
        out.maxSteps = std::max(out.maxSteps, t.max);
    });
}

/// One sample per pixel (settings.samplesPerPixel is handled by render()).
RenderResult renderFrame(const VolumeView& view, const Transform& xform, const RenderSettings& settings)
{
    const FrameParams base = makeFrameParams(settings, xform);
    VDBVOX_CHECK(settings.threads >= 0, "thread count must be positive, got ", settings.threads);
    RenderResult out;
    out.image = Image(base.width, base.height, settings.background);
    if (settings.keepStepImage) out.steps.assign(size_t(base.width) * size_t(base.height), 0u);
    out.threads = settings.threads > 0 ? settings.threads : hardwareThreads();
    out.rays = uint64_t(base.width) * uint64_t(base.height);

    tbb::task_arena arena(out.threads);
    const auto start = std::chrono::steady_clock::now();
    arena.execute([&] {
        std::visit(
            [&](const auto& v) {
                using View = std::decay_t<decltype(v)>;
                FrameParams fp = base;
                if (!settings.acceleration) {
                    // Stored normals: where each brick's normals are, no bands
                    // (brick_normals.h).
                    BrickNormals brickNormals;
                    if constexpr (HasBrickGrid<View>::value) {
                        if (fp.mode == RenderMode::First && fp.normals.enabled() && v.walksBricks())
                            brickNormals = BrickNormals::build(v.brickGrid(), fp.normals, false);
                    }
                    renderTiles(v, fp, StartDepthMap(), settings, brickNormals, out);
                    return;
                }
                // On the heap, not in this frame: every worker reads the view
                // copy inside it for every step (measured a little faster).
                const auto owned = std::make_unique<FrameAcceleration<View>>(v, fp.rays, fp.width, fp.height);
                const FrameAcceleration<View>& accel = *owned;
                fp.skip = accel.skipGrid().view();
                out.skipGridBytes = accel.skipGrid().bytes();
                out.skipGridCell = accel.skipGrid().enabled() ? accel.skipGrid().cellSize() : 0;
                out.brickBytes = accel.contentDataBytes();
                out.startDepthBytes = accel.startDepths().bytes();
                out.accelerationMilliseconds = accel.milliseconds();
                out.accelerationReused = accel.reused();
                // Accumulate with shadows: each voxel's shadow rays once per frame, not once per sample.
                std::vector<uint32_t> transmittance;
                const CoordBBox box = v.bounds();
                if (fp.mode == RenderMode::Accumulate && fp.shadows && fp.lightCount > 0 && !box.empty()) {
                    // One slot per block (the voxel when the block is 1) of the bounds, per light.
                    const int k = fp.shadowBlock;
                    const Coord lo(detail::floorDiv(box.min.x, k), detail::floorDiv(box.min.y, k),
                                   detail::floorDiv(box.min.z, k));
                    const Coord hi(detail::floorDiv(box.max.x, k), detail::floorDiv(box.max.y, k),
                                   detail::floorDiv(box.max.z, k));
                    const int32_t dim[3] = {hi.x - lo.x + 1, hi.y - lo.y + 1, hi.z - lo.z + 1};
                    const uint64_t cells = uint64_t(dim[0]) * uint64_t(dim[1]) * uint64_t(dim[2]);
                    const uint64_t bytes = cells * uint64_t(fp.lightCount) * sizeof(uint32_t);
                    if (bytes <= kMaxTransmittanceCacheBytes) {
                        transmittance.assign(cells * uint64_t(fp.lightCount), detail::TransmittanceCache::kUnset);
                        fp.transmittance = transmittance.data();
                        fp.cacheOrigin = lo;
                        for (int a = 0; a < 3; ++a) fp.cacheDim[a] = dim[a];
                        out.transmittanceCacheBytes = bytes;
                    }
                }
                // First hit with shadows: each light's clearance, so that shadow
                // rays stop short of the empty space before their light.
                std::vector<std::shared_ptr<const LightClearanceMap>> clearanceMaps;
                std::vector<LightClearanceView> clearances;
                if (fp.mode == RenderMode::First && fp.shadows && fp.lightCount > 0) {
                    const auto began = std::chrono::steady_clock::now();
                    bool any = false;
                    for (int l = 0; l < fp.lightCount; ++l) {
                        bool reused = false;
                        clearanceMaps.push_back(accel.lightClearance(fp.lights[l].position, reused));
                        any |= clearanceMaps.back()->enabled();
                        out.lightClearanceBytes += clearanceMaps.back()->bytes();
                        out.lightClearanceReused = out.lightClearanceReused || reused;
                        out.lightClearanceFine =
                            out.lightClearanceFine || clearanceMaps.back()->detail() == LightClearanceMap::Detail::Fine;
                    }
                    if (any) {
                        for (const auto& m : clearanceMaps) clearances.push_back(m->view());
                        fp.lightClearance = clearances.data();
                    }
                    out.accelerationMilliseconds +=
                        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
                }
                // Stored normals: where each brick's normals are, kept for the
                // content and the normals (brick_normals.h).
                std::shared_ptr<const BrickNormals> brickNormals;
                if (fp.mode == RenderMode::First && fp.normals.enabled()) {
                    const auto began = std::chrono::steady_clock::now();
                    brickNormals = accel.brickNormals(fp.normals);
                    out.accelerationMilliseconds +=
                        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
                }
                renderTiles(accel.view(), fp, accel.startDepths(), settings,
                            brickNormals ? *brickNormals : BrickNormals(), out);
            },
            view);
    });
    out.renderMilliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
}

} // namespace

std::vector<FirstHitRecord> walkFirstHits(const VolumeView& view, const std::vector<Ray>& rays, RaySimd simd)
{
    std::vector<FirstHitRecord> out(rays.size());
    std::visit(
        [&](const auto& v) {
            using View = std::decay_t<decltype(v)>;
            const PacketPath path = simd == RaySimd::Off ? PacketPath::None : packetPath(simd);
            if (path == PacketPath::None) {
                for (size_t i = 0; i < rays.size(); ++i) {
                    detail::FirstHitVisitor hit;
                    out[i].steps = v.march(rays[i], hit);
                    out[i].hit = hit.hit;
                    out[i].span = hit.span;
                }
                return;
            }
            if constexpr (HasBrickGrid<View>::value) {
#if VDBVOX_HAS_PACKETS
                if (v.walksBricks()) {
                    std::vector<detail::FirstHitVisitor> hits(rays.size());
                    std::vector<uint32_t> steps(rays.size());
                    auto run = laneCopy(path, packet::avx512::firstHitsOfRays<View>,
                                        packet::avx2::firstHitsOfRays<View>, packet::sse4::firstHitsOfRays<View>);
                    run(v, rays.data(), rays.size(), hits.data(), steps.data());
                    for (size_t i = 0; i < rays.size(); ++i) out[i] = {hits[i].hit, hits[i].span, steps[i]};
                    return;
                }
#endif
            }
            throw Error(detail::concat("walkFirstHits: the ", raySimdName(simd),
                                       " lanes walk brick grids only (a view with its cube table attached)"));
        },
        view);
    return out;
}

RenderResult CpuRenderer::render(const VolumeView& view, const Transform& xform, const RenderSettings& settings) const
{
    return renderWithSamples(settings, [&](const RenderSettings& s) { return renderFrame(view, xform, s); });
}

} // namespace vdbvox
