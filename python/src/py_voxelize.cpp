// py_voxelize.cpp — meshes and point clouds into voxels: vdbvox.voxelize
// (NumPy arrays, or any object with .vertices/.faces such as a
// trimesh.Trimesh) and vdbvox.voxelize_file.  Both run the step `vdbvox
// convert` runs for mesh input (tools/mesh_input.h), so the same mesh and
// options give the same voxels.  Runs on: host.
#include "bindings.h"

#include "mesh_input.h"

#include "vdbvox/base/error.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/volume/registry.h"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <cmath>
#include <cstdio>

namespace vdbvox::python {

namespace {

/// solid=False/None: the surface; True: "auto"; or a method name.
std::string solidMethod(nb::handle solid)
{
    if (solid.is_none()) return "";
    if (nb::isinstance<nb::bool_>(solid)) return nb::cast<bool>(solid) ? "auto" : "";
    if (nb::isinstance<nb::str>(solid)) {
        const std::string s = nb::cast<std::string>(solid);
        if (s == "auto" || s == "exact" || s == "winding") return s;
        throw UsageError("solid: expected True, False, 'auto', 'exact' or 'winding', got '" + s + "'");
    }
    throw UsageError("solid: expected True, False, 'auto', 'exact' or 'winding'");
}

cli::MeshVoxelizeOptions voxelizeOptions(std::optional<int> res, double voxelSize, int padding, nb::handle solid,
                                         bool thin, int threads, bool storeNormals)
{
    cli::MeshVoxelizeOptions o;
    if (res && voxelSize > 0.0) throw UsageError("give res or voxel_size, not both");
    if (res) {
        if (*res < 1 || *res > (1 << 16)) throw UsageError(detail::concat("res must be 1..65536, got ", *res));
        o.res = *res;
    }
    if (!(voxelSize >= 0.0) || !std::isfinite(voxelSize))
        throw UsageError(detail::concat("voxel_size must be a positive number, got ", voxelSize));
    if (padding < 0 || padding > 64) throw UsageError(detail::concat("padding must be 0..64, got ", padding));
    if (threads < 0) throw UsageError("threads must be >= 0 (0 = every core)");
    o.voxelSize = voxelSize;
    o.padding = padding;
    o.solid = solidMethod(solid);
    o.thin = thin;
    o.threads = threads;
    o.storeNormals = storeNormals;
    return o;
}

} // namespace

bool isMeshPair(nb::handle x)
{
    auto isTable = [](nb::handle a) { return nb::hasattr(a, "ndim") && nb::cast<int>(a.attr("ndim")) == 2; };
    if (!nb::isinstance<nb::tuple>(x) || nb::len(x) != 2) return false;
    const nb::tuple pair = nb::borrow<nb::tuple>(x);
    return isTable(pair[0]) && isTable(pair[1]);
}

Mesh meshFromArrays(nb::handle verticesArg, nb::handle facesArg, nb::handle colors, nb::handle normals, nb::handle uvs,
                    nb::handle texture)
{
    // Held as objects: a property may hand out a new array each time.
    nb::object vertices = nb::borrow(verticesArg);
    nb::object faces = nb::borrow(facesArg);
    if (!nb::hasattr(verticesArg, "__array_interface__") && nb::hasattr(verticesArg, "vertices")) {
        vertices = verticesArg.attr("vertices");
        if (faces.is_none() && nb::hasattr(verticesArg, "faces")) faces = verticesArg.attr("faces");
    }
    if (faces.is_none() && isMeshPair(verticesArg)) {
        const nb::tuple pair = nb::borrow<nb::tuple>(verticesArg);
        vertices = pair[0];
        faces = pair[1];
    }
    Mesh mesh;
    size_t nv = 0;
    const std::vector<double> p = readTable(vertices, "vertices", {3}, Accept::Real, nv);
    if (nv == 0) throw UsageError("vertices: the array is empty (a mesh needs at least 3 vertices, a cloud 1 point)");
    mesh.positions.resize(nv);
    for (size_t i = 0; i < nv; ++i) mesh.positions[i] = DVec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (!faces.is_none()) {
        size_t nf = 0;
        const std::vector<double> f = readTable(faces, "faces", {3}, Accept::Integer, nf);
        mesh.triangles.reserve(nf);
        for (size_t t = 0; t < nf; ++t) {
            std::array<uint32_t, 3> tri{};
            for (size_t k = 0; k < 3; ++k) {
                const double v = f[3 * t + k];
                if (v < 0 || v >= double(nv))
                    throw UsageError(detail::concat("faces[", t, ", ", k, "] = ", int64_t(v), " is out of range (", nv,
                                                    " vertices: indices are 0..", nv - 1, ")"));
                tri[k] = uint32_t(v);
            }
            if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
                ++mesh.skippedTriangles; // as the file readers do: a repeated index has no area
                continue;
            }
            mesh.triangles.push_back(tri);
        }
        if (mesh.triangles.empty())
            throw UsageError(detail::concat("faces: no usable triangle (", nf, " given, ", mesh.skippedTriangles,
                                            " repeat an index)"));
    }
    if (!colors.is_none()) {
        size_t n = 0, cols = 0;
        const std::vector<double> c = readTable(colors, "colors", {3, 4}, Accept::Byte, n, &cols);
        if (n != nv) throw UsageError(detail::concat("colors: ", n, " rows for ", nv, " vertices (one per vertex)"));
        mesh.vertexColours.resize(n);
        for (size_t i = 0; i < n; ++i)
            mesh.vertexColours[i] = Rgba8(uint8_t(c[i * cols]), uint8_t(c[i * cols + 1]), uint8_t(c[i * cols + 2]),
                                          cols == 4 ? uint8_t(c[i * cols + 3]) : uint8_t(255));
    }
    if (!normals.is_none()) {
        size_t n = 0;
        const std::vector<double> nrm = readTable(normals, "normals", {3}, Accept::Real, n);
        if (n != nv) throw UsageError(detail::concat("normals: ", n, " rows for ", nv, " vertices (one per vertex)"));
        mesh.normals.resize(n);
        for (size_t i = 0; i < n; ++i)
            mesh.normals[i] = Vec3(float(nrm[3 * i]), float(nrm[3 * i + 1]), float(nrm[3 * i + 2]));
    }
    mesh.triangleMaterial.assign(mesh.triangles.size(), -1);
    if (uvs.is_none() != texture.is_none()) throw UsageError("uvs and texture go together: give both or neither");
    if (!uvs.is_none()) {
        if (mesh.triangles.empty()) throw UsageError("uvs/texture colour triangles: give faces too");
        size_t n = 0;
        const std::vector<double> uv = readTable(uvs, "uvs", {2}, Accept::Real, n);
        if (n != nv)
            throw UsageError(detail::concat("uvs: ", n, " rows for ", nv, " vertices (one (u, v) per vertex)"));
        nb::object image = numpy().attr("asarray")(texture);
        nb::ndarray<nb::ro, uint8_t, nb::device::cpu, nb::ndim<3>> t;
        if (!nb::try_cast(image, t) || (t.shape(2) != 3 && t.shape(2) != 4) || t.shape(0) == 0 || t.shape(1) == 0)
            throw UsageError("texture: expected an (H, W, 3|4) uint8 image, row 0 at the top, got dtype " +
                             nb::cast<std::string>(image.attr("dtype").attr("name")));
        auto tex = std::make_shared<Texture>();
        tex->height = int(t.shape(0));
        tex->width = int(t.shape(1));
        tex->texels.resize(size_t(tex->width) * size_t(tex->height));
        const size_t channels = t.shape(2);
        for (size_t y = 0; y < t.shape(0); ++y)
            for (size_t x = 0; x < t.shape(1); ++x) {
                uint8_t c[4] = {0, 0, 0, 255};
                for (size_t k = 0; k < channels; ++k) c[k] = t(y, x, k);
                tex->texels[y * size_t(tex->width) + x] = Rgba8(c[0], c[1], c[2], c[3]);
            }
        mesh.texcoords.resize(n);
        for (size_t i = 0; i < n; ++i) mesh.texcoords[i] = glm::vec2(float(uv[2 * i]), float(uv[2 * i + 1]));
        mesh.triangleTexcoords = mesh.triangles;
        Material material;
        material.name = "texture";
        material.diffuse = Rgba8(255, 255, 255, 255);
        material.texture = std::move(tex);
        mesh.materials.push_back(std::move(material));
        mesh.triangleMaterial.assign(mesh.triangles.size(), 0);
    }
    return mesh;
}

namespace {

PyVolume voxelize(nb::handle vertices, nb::handle faces, std::optional<int> res, double voxelSize, int padding,
                  nb::handle solid, bool thin, nb::handle colors, nb::handle normals, nb::handle uvs,
                  nb::handle texture, const std::string& backend, int threads, const std::string& name,
                  bool storeNormals)
{
    const cli::MeshVoxelizeOptions o = voxelizeOptions(res, voxelSize, padding, solid, thin, threads, storeNormals);
    const BackendEntry& target = backendNamed(backend);
    const Mesh mesh = meshFromArrays(vertices, faces, colors, normals, uvs, texture);
    PyVolume out;
    out.volume = runReleased(threads, [&] { return cli::voxelizeMesh(mesh, name, o, target, out.stages); });
    return out;
}

PyVolume voxelizeFile(nb::handle pathObj, std::optional<int> res, double voxelSize, int padding, nb::handle solid,
                      bool thin, const std::string& backend, int threads, bool storeNormals)
{
    const std::string path = pathText(pathObj);
    const cli::MeshVoxelizeOptions o = voxelizeOptions(res, voxelSize, padding, solid, thin, threads, storeNormals);
    const BackendEntry& target = backendNamed(backend);
    PyVolume out;
    out.volume = runReleased(threads, [&] {
        cli::requireInputFile(path);
        if (!isMeshFile(path)) throw UsageError(path + ": a voxel file, not a mesh: vdbvox.load(path) reads it");
        return cli::voxelizeMeshFile(path, o, target, out.stages);
    });
    return out;
}

} // namespace

void bindVoxelize(nb::module_& m)
{
    m.def("voxelize", &voxelize, nb::arg("vertices"), nb::arg("faces") = nb::none(), nb::kw_only(),
          nb::arg("res") = nb::none(), nb::arg("voxel_size") = 0.0, nb::arg("padding") = 1, nb::arg("solid") = false,
          nb::arg("thin") = false, nb::arg("colors") = nb::none(), nb::arg("normals") = nb::none(),
          nb::arg("uvs") = nb::none(), nb::arg("texture") = nb::none(), nb::arg("backend") = "octree",
          nb::arg("threads") = 0, nb::arg("name") = "mesh", nb::arg("store_normals") = false,
          "Voxelizes a triangle mesh or a point cloud given as arrays: vertices (N, 3) float32/float64, faces "
          "(M, 3) integer indices (None: a point cloud), read_mesh()'s (vertices, faces) as one argument, or one "
          "object with .vertices and .faces (a "
          "trimesh.Trimesh works as it is).  res = voxels along the longest axis, padding included (default "
          "256), or voxel_size in mesh units.  solid: False = the conservative surface (thin=True: the thin "
          "6-separating one); True or 'auto' fills the inside (exact parity on closed meshes, the winding number "
          "on open or flipped ones); 'exact' or 'winding' force one.  colors (N, 3|4) uint8 per vertex; uvs (N, "
          "2) with texture (H, W, 3|4) uint8; normals (N, 3) for oriented point-cloud solids.  store_normals=True "
          "keeps each surface voxel's normal (the area-weighted normal of its triangles), which render() then "
          "shades with.  The same voxels "
          "as `vdbvox convert` gives the same mesh; name= labels messages.");
    m.def("voxelize_file", &voxelizeFile, nb::arg("path"), nb::kw_only(), nb::arg("res") = nb::none(),
          nb::arg("voxel_size") = 0.0, nb::arg("padding") = 1, nb::arg("solid") = false, nb::arg("thin") = false,
          nb::arg("backend") = "octree", nb::arg("threads") = 0, nb::arg("store_normals") = false,
          "Voxelizes a mesh or point-cloud file (.obj with .mtl colours and textures, .ply, .off, .stl, .xyz, "
          ".pts) exactly as `vdbvox convert FILE out --res ...` does; options as for voxelize().");
}

} // namespace vdbvox::python
