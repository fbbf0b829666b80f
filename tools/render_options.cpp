// render_options.cpp — shared camera/light/mode flags (host).
#include "render_options.h"

#include "vdbvox/volume/normal_field.h"
#include "cli_util.h"
#include "flag_rules.h"

#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/base/error.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/render/supersample.h"
#include "vdbvox/volume/volume.h"
#include "vdbvox/render/framing.h"

#if defined(VDBVOX_HAVE_CUDA)
#include "vdbvox/cuda/cuda_renderer.h"
#endif

#include <algorithm>
#include <cmath>
#include <variant>

namespace vdbvox::cli {

void addViewOptions(CLI::App& cmd, ViewOptions& o)
{
    cmd.add_option("--size", o.size, "image size WIDTHxHEIGHT (default 1280x720)");
    cmd.add_option("--fov", o.fov, "horizontal field of view in degrees (default 45)");
    cmd.add_option("--camera", o.camera, "camera position x,y,z in world units (default: frame the volume)");
    cmd.add_option("--look-at", o.lookAt, "point the camera looks at (default: centre of the voxels)");
    cmd.add_option("--up", o.up, "camera up vector for --look-at (default 0,1,0)");
    cmd.add_option("--rotation", o.rotation,
                   "camera orientation yaw,pitch,roll in degrees instead of --look-at (0,0,0 looks down -Z)");
    cmd.add_option("--light", o.lights,
                   "point light x,y,z[,r,g,b[,intensity[,radius]]] (repeatable; default: one above the camera)");
    cmd.add_flag("--shadows", o.shadows, "trace shadow rays to every light");
    cmd.add_option(
        "--normals", o.normals,
        "first hit: 'stored' (the per-voxel normals a volume carries, from convert/generate --store-normals), "
        "'face' (the thesis's cube-face normal) or 'gradient' (smooth, from neighbours); default: stored where "
        "the volume has them, else face");
    cmd.add_option("--ortho", o.ortho,
                   "orthographic projection showing this many world units across (default: perspective)");
    cmd.add_option("--orbit", o.orbit, "turn the camera this many degrees about the vertical axis through its target");
    cmd.add_option("--mode", o.mode, "compositing: first, average, mip, accumulate (default first)");
    cmd.add_option("--ambient", o.ambient, "ambient light level 0..1 (default 0.15)");
    cmd.add_option("--background", o.background, "background colour r,g,b[,a] in 0..1 (default transparent)");
    cmd.add_option("--opacity-threshold", o.opacityThreshold,
                   "accumulate: stop a ray once its opacity reaches this (default 0.99)");
    cmd.add_option("--spp", o.spp,
                   "anti-aliasing: samples per pixel, a square (1, 4, 9, 16, ... 64) on a k x k sub-pixel grid; "
                   "voxels and the polygon baseline take the same samples (default 1)");
    cmd.add_option("--shadow-block", o.shadowBlock,
                   "accumulate --shadows: light each block of N^3 voxels from its centre (1 = every voxel, exact; "
                   "2 or 4: 8x or 64x fewer shadow rays, within a stated error; default 1)");
    cmd.add_option("--threads", o.threads, "render threads (default: all)");
    cmd.add_flag("--no-acceleration", o.noAcceleration,
                 "octree/vdb: march every ray through the structure alone, without the per-frame skip grid "
                 "and octree bricks (same image; for measuring the structure itself)");
    cmd.add_option("--simd", o.simd,
                   "first hit through the octree, DAG or NanoVDB bricks: walk rays in SIMD lanes ('avx512': "
                   "sixteen, 'avx2': eight, 'sse4': four, slower) or one at a time ('off'); the same image every "
                   "way; default auto: the widest of avx512 and avx2 the CPU has, else off");

    FlagRules& rules = flagRules(cmd);
    for (const char* flag : {"--size", "--camera", "--look-at", "--rotation", "--orbit", "--mode", "--background"})
        rules.always(flag);
    rules.always("--fov").range(1e-3, 179.999);
    rules.always("--ortho").atLeast(0.0).meaning("0 = perspective");
    rules.always("--threads").atLeast(0.0).meaning("0 = every core");
    rules.always("--spp").range(1, kMaxSamplesPerPixel);
    rules.when("--up", kAimedCamera, "a camera aimed with --look-at or at the volume (--rotation sets its own up)");
    rules.when("--light", kLitRender, "shaded images (--mode first, or --mode accumulate with --shadows)");
    rules.when("--ambient", kLitRender, "shaded images (--mode first, or --mode accumulate with --shadows)")
        .range(0.0, 1.0);
    rules.when("--shadows", kFirstHit | kAccumulate, "--mode first and --mode accumulate");
    rules.when("--normals", kFirstHit, "--mode first");
    rules.when("--opacity-threshold", kAccumulate, "--mode accumulate").range(1e-6, 1.0);
    rules.when("--shadow-block", kAccumulate, "--mode accumulate (with --shadows)").range(1, 4);
    rules.when("--no-acceleration", kVoxelRender, "voxel renders (the mesh baseline has its own BVH)");
    rules.when("--simd", kVoxelRender, "voxel renders (the mesh baseline traces Embree's packets)");
}

RenderSettings makeRenderSettings(const ViewOptions& o, const Volume& volume, Statistics& notes)
{
    const WorldBox box = volume.worldBounds();
    RenderSettings s = makeRenderSettings(o, box.lo, box.hi, notes);
    applyStoredNormals(s, o, volume, notes);
    return s;
}

void applyStoredNormals(RenderSettings& settings, const ViewOptions& o, const Volume& volume, Statistics& notes,
                        const std::string& noteKey)
{
    settings.storedNormals = NormalView();
    if (settings.mode != RenderMode::First) {
        // Only first hits are shaded by a normal; saying "stored" here would
        // claim a shading the image does not have.
        notes.add(noteKey, detail::concat("none (--mode ", renderModeName(settings.mode), " shades no surface)"));
        return;
    }
    const bool wanted = o.normals == "stored" || o.normals == "auto";
    if (o.normals == "stored" && !volume.normals())
        throw Error("--normals stored: the volume has no stored normals (convert or generate it with "
                    "--store-normals; .binvox and .vox files cannot hold them)");
    if (wanted && volume.normals()) {
        settings.storedNormals = volume.normals()->view();
        notes.add(noteKey, detail::concat("stored (", volume.normals()->count(), " voxels; the others face)"));
    } else {
        notes.add(noteKey, settings.gradientNormals ? "gradient" : "face");
    }
}

RenderSettings makeRenderSettings(const ViewOptions& o, const DVec3& lo, const DVec3& hi, Statistics& notes)
{
    RenderSettings s;
    int width = 0, height = 0;
    parseImageSize(o.size, width, height);
    // Ranges are checked with the flags (checkFlags); these guard the callers
    // that build ViewOptions in code.
    if (!(o.fov > 0.0 && o.fov < 180.0)) throw UsageError(detail::concat("--fov must be in (0, 180), got ", o.fov));
    if (o.threads < 0) throw UsageError("--threads must be >= 0");
    if (!(o.ambient >= 0.0 && o.ambient <= 1.0)) throw UsageError("--ambient must be in 0..1");
    if (!(o.opacityThreshold > 0.0 && o.opacityThreshold <= 1.0))
        throw UsageError("--opacity-threshold must be in (0, 1]");
    if (!o.rotation.empty() && !o.lookAt.empty()) throw UsageError("give --rotation or --look-at, not both");
    if (o.lights.size() > size_t(kMaxLights))
        throw UsageError(detail::concat(o.lights.size(), " lights given, at most ", kMaxLights, " are supported"));
    s.mode = parseRenderMode(o.mode);
    if (o.normals != "auto" && o.normals != "stored" && o.normals != "face" && o.normals != "gradient")
        throw UsageError("--normals must be 'stored', 'face' or 'gradient', got '" + o.normals + "'");
    s.gradientNormals = o.normals == "gradient";
    if (!(o.ortho >= 0.0) || !std::isfinite(o.ortho)) throw UsageError("--ortho must be a positive width");
    if (!std::isfinite(o.orbit)) throw UsageError("--orbit must be a number of degrees");
    s.shadows = o.shadows;
    s.threads = o.threads;
    try {
        supersampleFactor(o.spp);
    } catch (const Error& e) {
        throw UsageError(std::string("--spp: ") + e.what());
    }
    s.samplesPerPixel = o.spp;
    if (o.shadowBlock != 1 && o.shadowBlock != 2 && o.shadowBlock != 4)
        throw UsageError(detail::concat("--shadow-block must be 1, 2 or 4, got ", o.shadowBlock));
    s.shadowBlock = o.shadowBlock;
    s.acceleration = !o.noAcceleration;
    s.simd = parseRaySimd(o.simd);
    s.ambient = Vec3(float(o.ambient));
    s.background = parseColourF(o.background, "--background");
    s.opacityThreshold = float(o.opacityThreshold);

    if (o.camera.empty() && o.lookAt.empty() && o.rotation.empty()) {
        s.camera = autoFrameCamera({lo, hi}, width, height, o.fov);
        notes.add("camera", "auto-framed");
    } else {
        Camera cam(width, height, o.fov);
        cam.setResolution(width, height);
        cam.setHorizontalFov(o.fov);
        const Camera framed = autoFrameCamera({lo, hi}, width, height, o.fov);
        const DVec3 eye = o.camera.empty() ? framed.position() : parseVec3(o.camera, "--camera");
        if (!o.rotation.empty()) {
            const DVec3 r = parseVec3(o.rotation, "--rotation");
            cam.setPosition(eye);
            cam.setRotation(r.x, r.y, r.z);
        } else {
            const DVec3 target = o.lookAt.empty() ? (lo + hi) * 0.5 : parseVec3(o.lookAt, "--look-at");
            if (target == eye) throw UsageError("--camera and --look-at are the same point");
            cam.lookAt(eye, target, parseVec3(o.up, "--up"));
        }
        s.camera = cam;
        notes.add("camera", "user");
    }
    if (o.orbit != 0.0) {
        // Rotate the eye about the vertical line through the point it looks at.
        const DVec3 eye = s.camera.position();
        const double dist = std::max(1e-12, glm::length(hi - lo));
        const DVec3 target = eye + s.camera.forward() * glm::dot((lo + hi) * 0.5 - eye, s.camera.forward());
        const double a = o.orbit * kPi / 180.0;
        const DVec3 r = eye - target;
        const DVec3 turned(r.x * std::cos(a) + r.z * std::sin(a), r.y, -r.x * std::sin(a) + r.z * std::cos(a));
        (void)dist;
        s.camera.lookAt(target + turned, target, s.camera.up());
        notes.add("orbit_deg", o.orbit);
    }
    if (o.ortho > 0.0) {
        s.camera.setOrthographic(o.ortho);
        notes.add("projection", "orthographic");
    }
    for (const auto& l : o.lights) s.lights.push_back(parseLight(l));
    if (s.lights.empty()) s.lights.push_back(autoLight({lo, hi}, s.camera));
    noteCameraPlacement(s.camera, lo, hi, notes);
    return s;
}

void noteCameraPlacement(const Camera& camera, const DVec3& lo, const DVec3& hi, Statistics& notes)
{
    const DVec3 eye = camera.position();
    if (eye.x >= lo.x && eye.y >= lo.y && eye.z >= lo.z && eye.x <= hi.x && eye.y <= hi.y && eye.z <= hi.z) {
        notes.add("camera_placement", "inside the volume's bounds (rays start among the voxels)");
        return;
    }
    // In front of a perspective camera means a positive distance along its
    // view direction; an orthographic one sees its whole forward half-space too.
    bool anyInFront = false;
    for (int c = 0; c < 8; ++c) {
        const DVec3 corner((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        anyInFront = anyInFront || glm::dot(corner - eye, camera.forward()) > 0.0;
    }
    if (!anyInFront) notes.add("warning", "the camera faces away from the volume: the image is background only");
}

bool showsOnlyBackground(const Image& image, const ViewOptions& o)
{
    const Vec4 background = parseColourF(o.background, "--background");
    // A small tolerance: supersampled backgrounds are averages of equal samples.
    for (const Vec4& p : image.pixels()) {
        const Vec4 d = glm::abs(p - background);
        if (std::max({d.x, d.y, d.z, d.w}) > 1e-6f) return false;
    }
    return true;
}

void requireSomethingShown(const Image& image, const ViewOptions& o, const Statistics& notes, const std::string& output,
                           const std::string& otherwise, const std::string& what)
{
    if (!showsOnlyBackground(image, o)) return;
    std::string why;
    for (const Statistics::Entry& e : notes.entries())
        if (e.key == "warning" && std::holds_alternative<std::string>(e.value))
            why += " (" + std::get<std::string>(e.value) + ")";
    throw Error(detail::concat("render: every pixel of ", what.empty() ? "the" : what, " ", image.width(), "x",
                               image.height(), " image", what.empty() ? "" : "s", " is background", why,
                               ": nothing written to ", output,
                               "; aim the camera at the voxels (--camera, --look-at, --orbit)", otherwise));
}

void requireCudaDevice()
{
#if defined(VDBVOX_HAVE_CUDA)
    std::string reason;
    if (!CudaRenderer::deviceAvailable(&reason)) throw Error("--device cuda: " + reason);
#else
    throw Error("--device cuda: this build has no CUDA renderer (configure with nvcc present "
                "and -DVDBVOX_WITH_CUDA=ON)");
#endif
}

int lodTreeDepth(const Volume& volume)
{
    if (const auto* tree = dynamic_cast<const OctreeVolume*>(&volume)) return tree->depth();
    if (const auto* dag = dynamic_cast<const DagVolume*>(&volume)) return dag->depth();
    return -1;
}

namespace {

/// The view to render: the volume's own, or a level of detail of the
/// octree or the DAG (truncated at a depth: the same cells in both).
VolumeView chooseView(const Volume& volume, int lod, Statistics& notes)
{
    if (lod < 0) return volume.view();
    const int depth = lodTreeDepth(volume);
    if (depth < 0) throw UsageError("--lod needs the octree or the dag backend (add --backend octree)");
    if (lod > depth) throw UsageError(detail::concat("--lod ", lod, " is deeper than the tree (depth ", depth, ")"));
    notes.add("lod_depth", lod);
    if (const auto* dag = dynamic_cast<const DagVolume*>(&volume)) return dag->dagView(depth - lod);
    return dynamic_cast<const OctreeVolume&>(volume).octreeView(depth - lod);
}

} // namespace

int parseLodOption(const std::string& text)
{
    if (text == "auto") return RenderTarget::kAutoLod;
    try {
        size_t used = 0;
        const int v = std::stoi(text, &used);
        if (used == text.size() && v >= 0) return v;
    } catch (const std::exception&) {}
    throw UsageError("--lod '" + text + "': expected auto or a tree depth (0 = the root cell)");
}

int autoLodDepth(const Camera& camera, const Volume& volume, int depth)
{
    const CoordBBox b = volume.bounds();
    if (b.empty()) return depth;
    const WorldBox box = volume.transform().worldBox(b);
    const DVec3 &lo = box.lo, &hi = box.hi;
    // World size of a pixel where the volume is nearest: there its cells
    // look largest.  A camera inside the bounds sees voxels at any size.
    double pixel = 0.0;
    if (camera.isOrthographic()) {
        pixel = camera.orthographicWidth() / camera.width();
    } else {
        const DVec3 nearest = glm::clamp(camera.position(), lo, hi);
        const double distance = glm::length(nearest - camera.position());
        pixel = 2.0 * distance * std::tan(glm::radians(camera.horizontalFov()) * 0.5) / camera.width();
    }
    const double voxel = volume.transform().voxelSize();
    int coarsen = 0;
    while (coarsen < depth && voxel * double(int64_t(2) << coarsen) <= pixel) ++coarsen;
    return depth - coarsen;
}

RenderResult renderVolume(const Volume& volume, const ViewOptions& view, const RenderTarget& target, Statistics& notes)
{
    if (target.device != "cpu" && target.device != "cuda")
        throw UsageError("unknown --device '" + target.device + "' (known: cpu, cuda)");
    if (target.device == "cuda") requireCudaDevice();
    RenderSettings settings = makeRenderSettings(view, volume, notes);
    settings.keepStepImage = target.keepStepImage;
    notes.add("mode", renderModeName(settings.mode));
    notes.add("shadows", settings.shadows ? "on" : "off");
    if (litRender(settings.mode, settings.shadows)) notes.add("lights", int(settings.lights.size()));
    else notes.add("lights", detail::concat("none (--mode ", renderModeName(settings.mode), " is unlit)"));
    if (volume.activeVoxelCount() == 0) notes.add("warning", "the volume is empty: the image is background only");
    int lod = target.lod;
    if (lod == RenderTarget::kAutoLod) {
        // Full detail (-1) unless a coarser depth keeps cells within a pixel.
        const int treeDepth = lodTreeDepth(volume);
        lod = -1;
        if (treeDepth < 0) {
            notes.add("lod", "auto: full detail (levels of detail need the octree or the dag backend)");
        } else {
            const int depth = autoLodDepth(settings.camera, volume, treeDepth);
            notes.add("lod", detail::concat("auto: depth ", depth, " of ", treeDepth, " (cells of ",
                                            int64_t(1) << (treeDepth - depth), " voxels per axis)"));
            if (depth < treeDepth) lod = depth;
        }
    }
    const VolumeView chosen = chooseView(volume, lod, notes);
    if (lod > 0 && settings.storedNormals.enabled()) {
        // A coarser level's cells are not the voxels the normals belong to.
        settings.storedNormals = NormalView();
        if (view.normals == "stored") throw UsageError("--normals stored shows full-resolution voxels; drop --lod");
        notes.add("normals", "face (stored normals are per full-resolution voxel; --lod renders coarser cells)");
    }
#if defined(VDBVOX_HAVE_CUDA)
    if (target.device == "cuda") return CudaRenderer().render(chosen, volume.transform(), settings);
#endif
    return CpuRenderer().render(chosen, volume.transform(), settings);
}

RenderResult renderMeshBaseline(const Mesh& mesh, const std::string& label, const ViewOptions& view, Statistics& notes,
                                double& buildMilliseconds)
{
    if (mesh.isPointCloud())
        throw Error(label + ": a point cloud (vertices, no faces): the Embree baseline ray-traces triangles; "
                            "voxelize it with vdbvox convert and render the voxels");
    const EmbreeRenderer embree(mesh);
    buildMilliseconds = embree.buildMilliseconds();
    DVec3 lo, hi;
    mesh.bounds(lo, hi);
    const RenderSettings settings = makeRenderSettings(view, lo, hi, notes);
    return embree.render(settings);
}

} // namespace vdbvox::cli
