// py_convert.cpp — files in and out, and procedural volumes: vdbvox.load,
// vdbvox.generate, vdbvox.read_mesh, vdbvox.read_image, vdbvox.write_image,
// vdbvox.backends.  Runs on: host.
#include "bindings.h"

#include "scene_options.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/volume/registry.h"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <cmath>

namespace vdbvox::python {

namespace {

PyVolume load(nb::handle pathObj, std::optional<std::string> backend, std::optional<std::string> grid,
              bool levelsetInterior, double densityScale, int threads, bool storeNormals)
{
    const std::string path = pathText(pathObj);
    OpenOptions options;
    options.gridName = grid.value_or("");
    options.levelSetInterior = levelsetInterior;
    options.levelSetNormals = storeNormals;
    options.densityScale = densityScale;
    PyVolume out;
    out.volume = runReleased(threads, [&] {
        if (isMeshFile(path))
            throw UsageError(path + ": a mesh, not a voxel file: vdbvox.voxelize_file(path, res=...) voxelizes it");
        cli::requireInputFile(path, false);
        Stopwatch sw;
        auto v = BackendRegistry::global().open(path, options);
        out.stages.add("load_ms", sw.milliseconds());
        if (backend && *backend != v->backendName()) {
            const BackendEntry& target = backendNamed(*backend);
            MemoryBudget::process().require(target.estimateBytes(v->extent(), v->activeVoxelCount()),
                                            "converting to the " + target.name + " backend");
            sw.restart();
            v = convertVolume(*v, target);
            v->activeVoxelCount();
            out.stages.add("build_ms", sw.milliseconds());
        }
        return v;
    });
    return out;
}

/// A shape parameter value as the CLI's --param syntax writes it (vectors with ';').
std::string paramText(nb::handle value)
{
    if (nb::isinstance<nb::bool_>(value)) return nb::cast<bool>(value) ? "1" : "0";
    if (nb::isinstance<nb::str>(value)) return nb::cast<std::string>(value);
    if (nb::isinstance<nb::int_>(value) || nb::isinstance<nb::float_>(value))
        return numbersText({nb::cast<double>(value)});
    std::string out;
    for (nb::handle item : value) out += (out.empty() ? "" : ";") + numbersText({nb::cast<double>(item)});
    return out;
}

PyVolume generate(std::optional<std::string> shape, std::optional<int> res, const std::string& backend,
                  nb::handle scene, std::optional<std::vector<std::string>> shapes, const std::vector<double>& colour,
                  std::optional<std::string> palette, std::optional<std::string> by, int threads, bool storeNormals,
                  const nb::kwargs& params)
{
    cli::SceneOptions o;
    o.shape = shape.value_or("");
    for (auto [key, value] : params)
        o.params += (o.params.empty() ? "" : ",") + nb::cast<std::string>(key) + "=" + paramText(value);
    if (shapes) o.shapeSpecs = *shapes;
    if (!scene.is_none()) {
        if (nb::isinstance<nb::dict>(scene))
            o.sceneText = nb::cast<std::string>(nb::module_::import_("json").attr("dumps")(scene));
        else o.sceneFile = pathText(scene);
    }
    if (colour.size() != 3 && colour.size() != 4) throw UsageError("color: expected (r, g, b) or (r, g, b, a)");
    o.colour = numbersText(colour);
    o.palette = palette.value_or("");
    o.paletteBy = by.value_or("");
    if (!o.params.empty() && o.shape.empty())
        throw UsageError("shape parameters (" + o.params +
                         ") go with a shape name; shapes=[...] specs and scene files carry their own");
    const BackendEntry& target = BackendRegistry::global().require(backend);
    PyVolume out;
    out.volume = runReleased(threads, [&] {
        const Scene built = cli::buildScene(o);
        // Messages start with what the caller named: the scene file, else the call
        // (the CLI starts them with its output file; "sphere: sphere covers ..." says nothing twice).
        const std::string label = o.sceneFile.empty() ? std::string("generate()") : o.sceneFile;
        const int n = cli::sceneResolution(built, res.value_or(-1), label);
        auto volume =
            cli::generateScene(built, o.label(), n, target, threads, MemoryBudget::process(), label, out.stages);
        if (storeNormals) out.stages.add("stored_normals", storeSceneNormals(*volume, *built.root, threads));
        return volume;
    });
    return out;
}

nb::tuple readMesh(nb::handle pathObj)
{
    const std::string path = pathText(pathObj);
    Mesh mesh = runReleased(0, [&] { return loadMesh(path); });
    std::vector<double> positions(mesh.positions.size() * 3);
    for (size_t i = 0; i < mesh.positions.size(); ++i)
        for (int k = 0; k < 3; ++k) positions[3 * i + size_t(k)] = mesh.positions[i][k];
    std::vector<int32_t> faces(mesh.triangles.size() * 3);
    for (size_t i = 0; i < mesh.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) faces[3 * i + size_t(k)] = int32_t(mesh.triangles[i][size_t(k)]);
    const size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    return nb::make_tuple(adoptArray(std::move(positions), {nv, size_t(3)}),
                          adoptArray(std::move(faces), {nf, size_t(3)}));
}

nb::ndarray<nb::numpy, float> imageArray(Image&& image)
{
    const size_t h = size_t(image.height()), w = size_t(image.width());
    std::vector<Vec4> pixels = std::move(image.pixels());
    static_assert(sizeof(Vec4) == 4 * sizeof(float), "Vec4 must be four packed floats");
    auto* owned = new std::vector<Vec4>(std::move(pixels));
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<Vec4>*>(p); });
    const size_t shape[3] = {h, w, 4};
    return nb::ndarray<nb::numpy, float>(reinterpret_cast<float*>(owned->data()), 3, shape, owner);
}

void writeImage(nb::handle pathObj, nb::handle arrayObj)
{
    const std::string path = pathText(pathObj);
    nb::object array = numpy().attr("asarray")(arrayObj);
    nb::ndarray<nb::ro, nb::device::cpu> a;
    const std::string dtype = nb::cast<std::string>(array.attr("dtype").attr("name"));
    if (!nb::try_cast(array, a) || a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4))
        throw UsageError("write_image: expected an (H, W, 4) or (H, W, 3) array of linear float values, got dtype " +
                         dtype);
    const auto code = nb::dlpack::dtype_code(a.dtype().code);
    if (code != nb::dlpack::dtype_code::Float || (a.dtype().bits != 32 && a.dtype().bits != 64))
        throw UsageError("write_image: expected float32 or float64 linear RGB(A) (as render() returns), got " + dtype +
                         "; 8-bit sRGB data: divide by 255 and linearise first");
    const size_t h = a.shape(0), w = a.shape(1), c = a.shape(2);
    if (h == 0 || w == 0 || h > 32768 || w > 32768)
        throw UsageError(detail::concat("write_image: width and height must be 1..32768, got ", w, "x", h));
    Image image{int(w), int(h)};
    const bool single = a.dtype().bits == 32;
    for (size_t y = 0; y < h; ++y)
        for (size_t x = 0; x < w; ++x) {
            float v[4] = {0, 0, 0, 1};
            for (size_t k = 0; k < c; ++k) {
                const int64_t at = int64_t(y) * a.stride(0) + int64_t(x) * a.stride(1) + int64_t(k) * a.stride(2);
                v[k] =
                    single ? static_cast<const float*>(a.data())[at] : float(static_cast<const double*>(a.data())[at]);
            }
            image.at(int(x), int(y)) = Vec4(v[0], v[1], v[2], v[3]);
        }
    runReleased(0, [&] {
        image.write(path);
        return 0;
    });
}

} // namespace

nb::ndarray<nb::numpy, float> toImageArray(Image&& image)
{
    return imageArray(std::move(image));
}

void bindConvert(nb::module_& m)
{
    m.def("load", &load, nb::arg("path"), nb::arg("backend") = nb::none(), nb::arg("grid") = nb::none(),
          nb::arg("levelset_interior") = false, nb::arg("density_scale") = 0.0, nb::arg("threads") = 0,
          nb::arg("store_normals") = false,
          "Reads a voxel file (.mxo .vdb .vxd .nvdb .binvox .vox), optionally into another backend.  For .vdb: "
          "grid= picks a grid by name ('#N' = the N-th), levelset_interior fills level sets, density_scale maps fog "
          "density to alpha (0 = chosen from the data), store_normals keeps a level set's SDF gradient as stored "
          "normals.  Meshes go through voxelize_file.");
    m.def("generate", &generate, nb::arg("shape") = nb::none(), nb::arg("res") = nb::none(),
          nb::arg("backend") = "octree", nb::arg("scene") = nb::none(), nb::arg("shapes") = nb::none(),
          nb::arg("color") = std::vector<double>{230, 140, 60}, nb::arg("palette") = nb::none(),
          nb::arg("by") = nb::none(), nb::arg("threads") = 0, nb::arg("store_normals") = false, nb::arg("params"),
          "A procedural volume over world [-1, 1]^3 at res^3 (default: the scene's, else 256), as `vdbvox "
          "generate` makes it.  Give one of: a shape name with its parameters as keywords "
          "(generate('sphere', res=128, radius=0.5, center=(0, 0.2, 0))), shapes=['sphere:radius=0.8', "
          "'box:half_size=0.5;0.5;0.9,op=difference'] (CSG layers in order), or scene= a dict or a JSON scene "
          "file (docs/FORMATS.md).  color is the default RGB(A) 0..255; palette (grey, heat, terrain, rainbow, "
          "ocean) and by (x, y, z, height, radius, density) colour by position instead.  store_normals=True keeps "
          "each surface voxel's normal (the implicit function's gradient), as `generate --store-normals` does.");
    m.def("read_mesh", &readMesh, nb::arg("path"),
          "(vertices (N, 3) float64, faces (M, 3) int32) of a mesh file (.obj .ply .off .stl; .xyz .pts give no "
          "faces), as vdbvox reads it (degenerate faces dropped).");
    m.def(
        "read_image",
        [](nb::handle pathObj) {
            const std::string path = pathText(pathObj); // with the GIL, before it is released
            return imageArray(runReleased(0, [&] { return Image::read(path); }));
        },
        nb::arg("path"), "An image file as (H, W, 4) float32 linear RGBA (8-bit formats are sRGB-decoded).");
    m.def("write_image", &writeImage, nb::arg("path"), nb::arg("array"),
          "Writes (H, W, 4|3) linear float RGB(A) (row 0 at the top, as render() returns); the extension picks "
          "the format (.png .exr .tif .jpg), 8-bit formats sRGB-encoded.  Atomic, like every output.");
    m.def(
        "set_memory_limit",
        [](nb::handle limit) {
            MemoryBudget budget = MemoryBudget::defaultBudget();
            if (nb::isinstance<nb::str>(limit)) budget.limitBytes = parseByteSize(nb::cast<std::string>(limit));
            else if (!limit.is_none()) {
                const int64_t bytes = nb::cast<int64_t>(limit);
                if (bytes <= 0) throw UsageError("set_memory_limit: the limit must be a positive number of bytes");
                budget.limitBytes = uint64_t(bytes);
            }
            MemoryBudget::setProcess(budget);
        },
        nb::arg("limit").none(),
        "The memory budget large allocations are checked against before they are made (MemoryError when over): "
        "bytes, or text like '512M', '8G' (the CLI's --max-memory); None restores the default (half of "
        "physical memory).");
    m.def(
        "memory_limit", [] { return MemoryBudget::process().limitBytes; },
        "The memory budget in bytes (set_memory_limit).");
    m.def(
        "backends", [] { return BackendRegistry::global().names(); },
        "The names of the backends and file formats this build knows.");
}

} // namespace vdbvox::python
