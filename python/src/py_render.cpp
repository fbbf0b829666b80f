// py_render.cpp — vdbvox.render: a Volume (or a voxel file) ray-cast on the
// CPU or the GPU, or a mesh ray-traced by Embree (the polygon baseline),
// into an (H, W, 4) float32 linear RGBA array and a statistics dict.  The
// arguments fill the same ViewOptions the CLI's flags fill and the render
// runs through the same call (tools/render_options.h), so equal arguments
// give the CLI's image bit for bit.  Runs on: host (and the GPU for
// device='cuda').
#include "bindings.h"

#include "render_options.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/volume/registry.h"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

namespace vdbvox::python {

namespace {

std::string vec3Text(const std::optional<std::vector<double>>& v, const char* what)
{
    if (!v) return "";
    if (v->size() != 3) throw UsageError(detail::concat(what, ": expected (x, y, z), got ", v->size(), " values"));
    return numbersText(*v);
}

/// A light: (x, y, z[, r, g, b[, intensity[, radius]]]) as a sequence, or a
/// dict with position, color, intensity, radius.
std::string lightText(nb::handle light)
{
    std::vector<double> v;
    if (nb::isinstance<nb::dict>(light)) {
        nb::dict d = nb::borrow<nb::dict>(light);
        for (auto [key, value] : d) {
            const std::string k = nb::cast<std::string>(key);
            if (k != "position" && k != "color" && k != "intensity" && k != "radius")
                throw UsageError("lights: unknown key '" + k + "' (known: position, color, intensity, radius)");
        }
        if (!d.contains("position")) throw UsageError("lights: a light dict needs a 'position'");
        v = nb::cast<std::vector<double>>(d["position"]);
        if (v.size() != 3) throw UsageError("lights: position must be (x, y, z)");
        const bool more = d.contains("color") || d.contains("intensity") || d.contains("radius");
        if (more) {
            const std::vector<double> c =
                d.contains("color") ? nb::cast<std::vector<double>>(d["color"]) : std::vector<double>{1, 1, 1};
            if (c.size() != 3) throw UsageError("lights: color must be (r, g, b), linear, >= 0");
            v.insert(v.end(), c.begin(), c.end());
            v.push_back(d.contains("intensity") ? nb::cast<double>(d["intensity"]) : 1.0);
            if (d.contains("radius")) v.push_back(nb::cast<double>(d["radius"]));
        }
    } else {
        v = nb::cast<std::vector<double>>(light);
    }
    return numbersText(v);
}

cli::ViewOptions viewOptions(int width, int height, const std::string& mode, std::optional<std::vector<double>> camera,
                             std::optional<std::vector<double>> lookAt, const std::vector<double>& up,
                             std::optional<std::vector<double>> rotation, double fov, nb::handle lights, bool shadows,
                             const std::string& normals, double ortho, double orbit, double ambient,
                             const std::vector<double>& background, double opacityThreshold, int spp, int shadowBlock,
                             int threads, bool acceleration, const std::string& simd)
{
    cli::ViewOptions o;
    o.size = detail::concat(width, "x", height);
    o.mode = mode;
    o.camera = vec3Text(camera, "camera");
    o.lookAt = vec3Text(lookAt, "look_at");
    o.up = vec3Text(up, "up");
    o.rotation = vec3Text(rotation, "rotation");
    o.fov = fov;
    if (!lights.is_none())
        for (nb::handle l : lights) o.lights.push_back(lightText(l));
    o.shadows = shadows;
    o.normals = normals;
    o.ortho = ortho;
    o.orbit = orbit;
    o.ambient = ambient;
    if (background.size() != 3 && background.size() != 4)
        throw UsageError("background: expected (r, g, b) or (r, g, b, a) in 0..1");
    o.background = numbersText(background);
    o.opacityThreshold = opacityThreshold;
    o.spp = spp;
    o.shadowBlock = shadowBlock;
    o.threads = threads;
    o.noAcceleration = !acceleration;
    o.simd = simd;
    return o;
}

nb::tuple render(nb::handle target, int width, int height, const std::string& mode,
                 std::optional<std::vector<double>> camera, std::optional<std::vector<double>> lookAt,
                 const std::vector<double>& up, std::optional<std::vector<double>> rotation, double fov,
                 nb::handle lights, bool shadows, const std::string& normals, double ortho, double orbit,
                 double ambient, const std::vector<double>& background, double opacityThreshold, int spp,
                 int shadowBlock, const std::string& device, int threads, nb::handle lodArg, bool acceleration,
                 const std::string& simd, nb::handle faces)
{
    if (width < 1 || height < 1 || width > 32768 || height > 32768)
        throw UsageError(detail::concat("width and height must be 1..32768, got ", width, "x", height));
    const cli::ViewOptions view =
        viewOptions(width, height, mode, camera, lookAt, up, rotation, fov, lights, shadows, normals, ortho, orbit,
                    ambient, background, opacityThreshold, spp, shadowBlock, threads, acceleration, simd);
    MemoryBudget::process().require(uint64_t(width) * uint64_t(height) * sizeof(Vec4) * uint64_t(std::max(spp, 1)),
                                    detail::concat("a ", width, "x", height, " image at ", spp, " samples per pixel"));
    // lod: None (full detail), "auto" or a tree depth, as the CLI's --lod.
    int lod = -1;
    if (nb::isinstance<nb::str>(lodArg)) lod = cli::parseLodOption(nb::cast<std::string>(lodArg));
    else if (!lodArg.is_none()) lod = cli::parseLodOption(std::to_string(nb::cast<int>(lodArg)));
    Statistics notes;
    RenderResult result;
    // call_ms: the C++ call itself (settings, the frame buffer, the render),
    // what a C++ caller of the same function pays; bench_python compares it
    // with the time around the Python call.
    Stopwatch call;
    if (nb::isinstance<PyVolume>(target)) {
        const PyVolume& v = nb::cast<const PyVolume&>(target);
        if (!v.volume) throw UsageError("this Volume is empty (moved from)");
        result = runReleased(0, [&] {
            call.restart();
            return cli::renderVolume(*v.volume, view, cli::RenderTarget{device, lod, false}, notes);
        });
    } else if (nb::isinstance<nb::str>(target) || nb::hasattr(target, "__fspath__")) {
        const std::string path = pathText(target);
        result = runReleased(0, [&] {
            cli::requireInputFile(path);
            if (isMeshFile(path)) {
                if (device != "cpu")
                    throw UsageError("the mesh baseline runs on the CPU (Embree); drop device='" + device + "'");
                const Mesh mesh = loadMesh(path);
                double buildMs = 0.0;
                RenderResult r = cli::renderMeshBaseline(mesh, path, view, notes, buildMs);
                notes.add("bvh_build_ms", buildMs);
                return r;
            }
            const auto volume = BackendRegistry::global().open(path);
            return cli::renderVolume(*volume, view, cli::RenderTarget{device, lod, false}, notes);
        });
    } else {
        // A mesh as arrays or an object with .vertices/.faces: the Embree baseline.
        if (device != "cpu")
            throw UsageError("the mesh baseline runs on the CPU (Embree); drop device='" + device + "'");
        const bool hasFaces =
            !faces.is_none() || (nb::hasattr(target, "faces") && nb::hasattr(target, "vertices")) || isMeshPair(target);
        if (!hasFaces)
            throw UsageError("render: expected a Volume, a file path, or a mesh (vertices with faces=, read_mesh()'s "
                             "(vertices, faces), or an object with .vertices and .faces)");
        const Mesh mesh = meshFromArrays(target, faces, nb::none(), nb::none(), nb::none(), nb::none());
        result = runReleased(0, [&] {
            double buildMs = 0.0;
            RenderResult r = cli::renderMeshBaseline(mesh, "mesh", view, notes, buildMs);
            notes.add("bvh_build_ms", buildMs);
            return r;
        });
    }
    const double callMs = call.milliseconds();
    Statistics stats = result.statistics();
    stats.append(notes);
    stats.add("call_ms", callMs);
    return nb::make_tuple(toImageArray(std::move(result.image)), toDict(stats));
}

} // namespace

void bindRender(nb::module_& m)
{
    m.def("render", &render, nb::arg("target"), nb::arg("width") = 1280, nb::arg("height") = 720, nb::kw_only(),
          nb::arg("mode") = "first", nb::arg("camera") = nb::none(), nb::arg("look_at") = nb::none(),
          nb::arg("up") = std::vector<double>{0, 1, 0}, nb::arg("rotation") = nb::none(), nb::arg("fov") = 45.0,
          nb::arg("lights") = nb::none(), nb::arg("shadows") = false, nb::arg("normals") = "auto",
          nb::arg("ortho") = 0.0, nb::arg("orbit") = 0.0, nb::arg("ambient") = 0.15,
          nb::arg("background") = std::vector<double>{0, 0, 0, 0}, nb::arg("opacity_threshold") = 0.99,
          nb::arg("spp") = 1, nb::arg("shadow_block") = 1, nb::arg("device") = "cpu", nb::arg("threads") = 0,
          nb::arg("lod") = nb::none(), nb::arg("acceleration") = true, nb::arg("simd") = "auto",
          nb::arg("faces") = nb::none(),
          "Renders `target` — a Volume, a voxel or mesh file path, or a mesh (vertices with faces=, read_mesh()'s "
          "(vertices, faces), or an object "
          "with .vertices/.faces, ray-traced by Embree as the polygon baseline) — and returns (image, stats): "
          "image is (height, width, 4) float32 linear RGBA, row 0 at the top; stats is a dict (render_ms, rays, "
          "camera, ...).  The arguments are the `vdbvox render` flags: mode first|average|mip|accumulate; camera, "
          "look_at, up, rotation (yaw, pitch, roll) as (x, y, z) (default: framed on the voxels); fov in degrees; "
          "lights a list of (x, y, z[, r, g, b[, intensity[, radius]]]) or dicts (position, color, intensity, "
          "radius); shadows; normals auto|stored|face|gradient (auto: the stored normals where the volume has them, "
          "else face); ortho view width (0 = perspective); orbit degrees; ambient "
          "0..1; background (r, g, b[, a]) 0..1; opacity_threshold for accumulate; spp samples per pixel (1, 4, 9, ... "
          "64: "
          "anti-aliasing on a k x k sub-pixel grid, the same for voxels and meshes); shadow_block 1|2|4 (accumulate "
          "with shadows: light per block of voxels); device cpu|cuda (never a "
          "silent fallback); threads (0 = all); lod = octree depth or 'auto' (the coarsest whose cells stay within a "
          "pixel); acceleration=False marches the structure "
          "alone; simd auto|off|sse4|avx2|avx512 walks first-hit rays through brick grids in SIMD lanes (auto: the "
          "widest of avx512 and avx2 the CPU has, else off = one ray at a time; the same image).  The same arguments "
          "give the CLI's image bit "
          "for bit.");
}

} // namespace vdbvox::python
