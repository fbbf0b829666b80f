// py_volume.cpp — vdbvox.Volume: one voxel volume in any backend, its
// properties, its voxels as NumPy arrays (coords, colors, to_dense) and its
// edits; vdbvox.from_dense and vdbvox.from_coords.  Runs on: host.
//
// Copies: coords(), colors() and to_dense() each fill one new array that
// NumPy then owns (no second copy); from_dense/from_coords/insert read the
// caller's array once into the voxel batch the backend builds from.
#include "bindings.h"

#include "volume_output.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/volume/registry.h"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <array>
#include <cmath>
#include <limits>

namespace vdbvox::python {

namespace {

using Int3 = std::tuple<int64_t, int64_t, int64_t>;
using Real3 = std::tuple<double, double, double>;

Real3 tuple3(const DVec3& v)
{
    return {v.x, v.y, v.z};
}
Int3 tuple3(const Coord& c)
{
    return {c.x, c.y, c.z};
}

Coord toCoord(double x, double y, double z, const char* what)
{
    for (double v : {x, y, z})
        if (!(v >= double(std::numeric_limits<int32_t>::min()) && v <= double(std::numeric_limits<int32_t>::max())))
            throw UsageError(detail::concat(what, ": coordinate ", v, " is outside the 32-bit index range"));
    return Coord(int32_t(x), int32_t(y), int32_t(z));
}

Rgba8 colourFrom(const std::vector<double>& c, const char* what)
{
    if (c.size() != 3 && c.size() != 4)
        throw UsageError(
            detail::concat(what, ": expected (r, g, b) or (r, g, b, a) in 0..255, got ", c.size(), " values"));
    for (double v : c)
        if (!(v >= 0.0 && v <= 255.0) || v != std::floor(v))
            throw UsageError(detail::concat(what, ": components must be whole numbers 0..255, got ", v));
    return Rgba8(uint8_t(c[0]), uint8_t(c[1]), uint8_t(c[2]), uint8_t(c.size() == 4 ? c[3] : 255.0));
}

/// Per-row colours read from an (N,3|4) uint8 or float array.
std::vector<Rgba8> coloursFrom(nb::handle colors, size_t expectedRows, const char* what)
{
    size_t rows = 0, cols = 0;
    const std::vector<double> c = readTable(colors, what, {3, 4}, Accept::Colour, rows, &cols);
    if (rows != expectedRows)
        throw UsageError(detail::concat(what, ": ", rows, " rows for ", expectedRows, " items (one colour per item)"));
    const std::string kind = nb::cast<std::string>(numpy().attr("asarray")(colors).attr("dtype").attr("kind"));
    const bool bytes = kind == "i" || kind == "u"; // integers are 0..255, floats 0..1
    std::vector<Rgba8> out(rows);
    for (size_t i = 0; i < rows; ++i) {
        const double* p = &c[i * cols];
        for (size_t k = 0; k < cols; ++k) {
            if (!bytes && !(p[k] >= 0.0 && p[k] <= 1.0))
                throw UsageError(detail::concat(what, "[", i, ", ", k, "] is ", p[k],
                                                ": float colours are 0..1 (integer ones 0..255)"));
            if (bytes && !(p[k] >= 0.0 && p[k] <= 255.0))
                throw UsageError(detail::concat(what, "[", i, ", ", k, "] is ", p[k], ": integer colours are 0..255"));
        }
        if (bytes) out[i] = Rgba8(uint8_t(p[0]), uint8_t(p[1]), uint8_t(p[2]), uint8_t(cols == 4 ? p[3] : 255));
        else out[i] = Rgba8::fromFloat(float(p[0]), float(p[1]), float(p[2]), cols == 4 ? float(p[3]) : 1.0f);
    }
    return out;
}

std::vector<Coord> coordsFrom(nb::handle coords, const char* what)
{
    size_t rows = 0;
    const std::vector<double> c = readTable(coords, what, {3}, Accept::Integer, rows);
    std::vector<Coord> out(rows);
    for (size_t i = 0; i < rows; ++i) out[i] = toCoord(c[3 * i], c[3 * i + 1], c[3 * i + 2], what);
    return out;
}

Transform transformFrom(double voxelSize, const std::vector<double>& origin)
{
    if (!(voxelSize > 0.0) || !std::isfinite(voxelSize))
        throw UsageError(detail::concat("voxel_size must be a positive number, got ", voxelSize));
    if (origin.size() != 3) throw UsageError("origin: expected (x, y, z)");
    return Transform(voxelSize, DVec3(origin[0], origin[1], origin[2]));
}

PyVolume buildFrom(std::vector<VoxelRecord>&& voxels, const CoordBBox& extent, const Transform& xform,
                   const std::string& backend, int threads)
{
    const BackendEntry& entry = backendNamed(backend);
    PyVolume out;
    out.volume = runReleased(threads, [&] {
        auto v = entry.create(extent, xform);
        v->insertBatch(voxels.data(), voxels.size());
        v->activeVoxelCount(); // completes deferred builds with the GIL released
        return v;
    });
    return out;
}

PyVolume fromDense(nb::handle object, double voxelSize, const std::vector<double>& origin, const std::string& backend,
                   const std::vector<double>& colour, int threads)
{
    nb::object array = numpy().attr("asarray")(object);
    nb::ndarray<nb::ro, nb::device::cpu> a;
    const std::string dtype = nb::cast<std::string>(array.attr("dtype").attr("name"));
    if (!nb::try_cast(array, a)) throw UsageError("from_dense: expected a NumPy array, got dtype " + dtype);
    const bool rgba = a.ndim() == 4;
    if (!(a.ndim() == 3 || (a.ndim() == 4 && a.shape(3) == 4)))
        throw UsageError(detail::concat("from_dense: expected an (X, Y, Z) occupancy array or an (X, Y, Z, 4) uint8 "
                                        "RGBA array, got ",
                                        a.ndim(), " dimensions"));
    const auto code = nb::dlpack::dtype_code(a.dtype().code);
    if (rgba && !(code == nb::dlpack::dtype_code::UInt && a.dtype().bits == 8))
        throw UsageError("from_dense: an (X, Y, Z, 4) array holds RGBA bytes: expected uint8, got " + dtype);
    if (!rgba && code == nb::dlpack::dtype_code::Complex)
        throw UsageError("from_dense: expected bool or numbers (non-zero = occupied), got " + dtype);
    for (size_t i = 0; i < 3; ++i)
        if (a.shape(i) == 0 || a.shape(i) > size_t(std::numeric_limits<int32_t>::max()))
            throw UsageError(detail::concat("from_dense: every axis needs 1 .. 2^31-1 voxels, got ", a.shape(i)));
    // Occupancy is "non-zero" in whatever dtype: compare through NumPy once
    // (a bool mask), then read bytes.
    nb::object occupiedObj = rgba ? nb::object(array[nb::make_tuple(nb::ellipsis(), 3)].attr("__ne__")(0))
                                  : nb::object(array.attr("__ne__")(0));
    nb::ndarray<nb::ro, bool, nb::device::cpu, nb::ndim<3>> occupied = nb::cast<decltype(occupied)>(occupiedObj);
    const Rgba8 fill = colourFrom(colour, "color");
    const size_t nx = a.shape(0), ny = a.shape(1), nz = a.shape(2);
    std::vector<VoxelRecord> voxels;
    {
        const nb::gil_scoped_release released;
        const bool* mask = occupied.data();
        const int64_t sx = occupied.stride(0), sy = occupied.stride(1), sz = occupied.stride(2);
        const uint8_t* bytes = rgba ? static_cast<const uint8_t*>(a.data()) : nullptr;
        for (size_t x = 0; x < nx; ++x)
            for (size_t y = 0; y < ny; ++y)
                for (size_t z = 0; z < nz; ++z) {
                    if (!mask[int64_t(x) * sx + int64_t(y) * sy + int64_t(z) * sz]) continue;
                    Rgba8 value = fill;
                    if (bytes) {
                        const int64_t at =
                            int64_t(x) * a.stride(0) + int64_t(y) * a.stride(1) + int64_t(z) * a.stride(2);
                        const int64_t c = a.stride(3);
                        value = Rgba8(bytes[at], bytes[at + c], bytes[at + 2 * c], bytes[at + 3 * c]);
                    }
                    voxels.push_back({Coord(int32_t(x), int32_t(y), int32_t(z)), value});
                }
    }
    return buildFrom(std::move(voxels), CoordBBox::fromDim(int32_t(nx), int32_t(ny), int32_t(nz)),
                     transformFrom(voxelSize, origin), backend, threads);
}

PyVolume fromCoords(nb::handle coordsObj, nb::handle colorsObj, double voxelSize, const std::vector<double>& origin,
                    const std::string& backend, std::optional<std::tuple<Int3, Int3>> extentArg,
                    const std::vector<double>& colour, int threads)
{
    const std::vector<Coord> coords = coordsFrom(coordsObj, "coords");
    std::vector<Rgba8> colours;
    if (!colorsObj.is_none()) colours = coloursFrom(colorsObj, coords.size(), "colors");
    const Rgba8 fill = colourFrom(colour, "color");
    CoordBBox extent;
    if (extentArg) {
        const auto& [lo, hi] = *extentArg;
        extent =
            CoordBBox(toCoord(double(std::get<0>(lo)), double(std::get<1>(lo)), double(std::get<2>(lo)), "extent"),
                      toCoord(double(std::get<0>(hi)), double(std::get<1>(hi)), double(std::get<2>(hi)), "extent"));
        if (extent.empty()) throw UsageError("extent: every max must be >= its min (the box is inclusive)");
    } else {
        for (const Coord& c : coords) extent.expand(c);
        if (coords.empty())
            throw UsageError("from_coords: no coordinates and no extent= (the volume's index box is unknown)");
    }
    std::vector<VoxelRecord> voxels(coords.size());
    for (size_t i = 0; i < coords.size(); ++i) {
        if (!extent.contains(coords[i]))
            throw UsageError(detail::concat("coords[", i, "] = (", coords[i].x, ", ", coords[i].y, ", ", coords[i].z,
                                            ") lies outside extent (", extent.min.x, ", ", extent.min.y, ", ",
                                            extent.min.z, ") .. (", extent.max.x, ", ", extent.max.y, ", ",
                                            extent.max.z, ")"));
        voxels[i] = {coords[i], colours.empty() ? fill : colours[i]};
    }
    return buildFrom(std::move(voxels), extent, transformFrom(voxelSize, origin), backend, threads);
}

nb::object boxTuple(const CoordBBox& box)
{
    if (box.empty()) return nb::none();
    return nb::cast(std::make_tuple(tuple3(box.min), tuple3(box.max)));
}

const Volume& volumeOf(const PyVolume& v)
{
    if (!v.volume) throw UsageError("this Volume is empty (moved from); make a new one");
    return *v.volume;
}
Volume& volumeOf(PyVolume& v)
{
    if (!v.volume) throw UsageError("this Volume is empty (moved from); make a new one");
    return *v.volume;
}

Coord checkedCoord(const Volume& v, const Int3& c, const char* what)
{
    const Coord coord = toCoord(double(std::get<0>(c)), double(std::get<1>(c)), double(std::get<2>(c)), what);
    const CoordBBox e = v.extent();
    if (!e.contains(coord))
        throw UsageError(detail::concat(what, ": (", coord.x, ", ", coord.y, ", ", coord.z,
                                        ") lies outside the volume's extent (", e.min.x, ", ", e.min.y, ", ", e.min.z,
                                        ") .. (", e.max.x, ", ", e.max.y, ", ", e.max.z, ")"));
    return coord;
}

} // namespace

void bindVolume(nb::module_& m)
{
    nb::class_<PyVolume>(m, "Volume",
                         "A sparse (or dense) voxel volume in one backend: 'octree' (the MX octree), 'dag' (the sparse "
                         "voxel DAG), 'vdb' (OpenVDB) "
                         "or 'dense'.  Each voxel is an RGBA8 colour; alpha 0 means empty.  Index space is integer "
                         "(x, y, z); world = origin + index * voxel_size.  Make one with vdbvox.load, voxelize, "
                         "voxelize_file, generate, from_dense or from_coords.")
        .def_prop_ro(
            "backend", [](const PyVolume& v) { return std::string(volumeOf(v).backendName()); },
            "The backend holding the voxels: 'octree', 'vdb' or 'dense'.")
        .def_prop_ro(
            "shape",
            [](const PyVolume& v) {
                const CoordBBox e = volumeOf(v).extent();
                return Int3(e.dim(0), e.dim(1), e.dim(2));
            },
            "(X, Y, Z): voxels along each axis of the extent (the grid the volume was made for).")
        .def_prop_ro(
            "extent", [](const PyVolume& v) { return boxTuple(volumeOf(v).extent()); },
            "((xmin, ymin, zmin), (xmax, ymax, zmax)): the inclusive index box of the grid.")
        .def_prop_ro(
            "bounds", [](const PyVolume& v) { return boxTuple(volumeOf(v).bounds()); },
            "The inclusive index box of the occupied voxels, or None when the volume is empty.")
        .def_prop_ro(
            "world_bounds",
            [](const PyVolume& v) {
                const WorldBox b = volumeOf(v).worldBounds();
                return std::make_tuple(tuple3(b.lo), tuple3(b.hi));
            },
            "((x0, y0, z0), (x1, y1, z1)): the world box of the occupied voxels (of the extent when empty).")
        .def_prop_ro(
            "voxel_size", [](const PyVolume& v) { return volumeOf(v).transform().voxelSize(); },
            "Edge length of one voxel in world units.")
        .def_prop_ro(
            "origin", [](const PyVolume& v) { return tuple3(volumeOf(v).transform().origin()); },
            "World position of index (0, 0, 0)'s lower corner.")
        .def_prop_ro(
            "memory_bytes", [](const PyVolume& v) { return uint64_t(volumeOf(v).memoryBytes()); },
            "Bytes of the voxel structure itself.")
        .def_prop_ro(
            "stages", [](const PyVolume& v) { return toDict(v.stages); },
            "What the call that made this volume reported: timings (load_ms, voxelize_ms, build_ms, ...), and for "
            "solids the method and why (solid_method, solid_reason).")
        .def(
            "__len__", [](const PyVolume& v) { return size_t(volumeOf(v).activeVoxelCount()); },
            "The number of occupied voxels.")
        .def(
            "__repr__",
            [](const PyVolume& v) {
                if (!v.volume) return std::string("<vdbvox.Volume (empty)>");
                const CoordBBox e = v.volume->extent();
                return detail::concat("<vdbvox.Volume ", v.volume->backendName(), " ", e.dim(0), "x", e.dim(1), "x",
                                      e.dim(2), ", ", v.volume->activeVoxelCount(), " voxels, voxel_size ",
                                      v.volume->transform().voxelSize(), ">");
            },
            "Backend, extent, voxel count and voxel size.")
        .def(
            "coords",
            [](const PyVolume& self) {
                const Volume& v = volumeOf(self);
                std::vector<int32_t> out;
                {
                    const nb::gil_scoped_release released;
                    out.reserve(size_t(v.activeVoxelCount()) * 3);
                    v.forEachActive([&](const Coord& c, Rgba8) {
                        out.push_back(c.x);
                        out.push_back(c.y);
                        out.push_back(c.z);
                    });
                }
                const size_t n = out.size() / 3;
                return adoptArray(std::move(out), {n, size_t(3)});
            },
            "(K, 3) int32: the index of every occupied voxel, in the backend's order (the same order as colors()). "
            "One new array; nothing else is allocated.")
        .def(
            "colors",
            [](const PyVolume& self) {
                const Volume& v = volumeOf(self);
                std::vector<uint8_t> out;
                {
                    const nb::gil_scoped_release released;
                    out.reserve(size_t(v.activeVoxelCount()) * 4);
                    v.forEachActive([&](const Coord&, Rgba8 c) {
                        out.push_back(c.r());
                        out.push_back(c.g());
                        out.push_back(c.b());
                        out.push_back(c.a());
                    });
                }
                const size_t n = out.size() / 4;
                return adoptArray(std::move(out), {n, size_t(4)});
            },
            "(K, 4) uint8 RGBA of every occupied voxel, in the order of coords().")
        .def(
            "normals",
            [](const PyVolume& self) {
                const Volume& v = volumeOf(self);
                std::vector<int32_t> coords;
                std::vector<float> normals;
                if (const auto& field = v.normals()) {
                    const nb::gil_scoped_release released;
                    coords.reserve(size_t(field->count()) * 3);
                    normals.reserve(size_t(field->count()) * 3);
                    field->forEach([&](const NormalRecord& r) {
                        const Vec3 n = decodeOctahedral(r.code);
                        coords.insert(coords.end(), {r.coord.x, r.coord.y, r.coord.z});
                        normals.insert(normals.end(), {n.x, n.y, n.z});
                    });
                }
                const size_t n = coords.size() / 3;
                return nb::make_tuple(adoptArray(std::move(coords), {n, size_t(3)}),
                                      adoptArray(std::move(normals), {n, size_t(3)}));
            },
            "The stored normals as (coords, normals): (K, 3) int32 voxel indices and (K, 3) float32 unit normals, "
            "decoded from their 16-bit octahedral codes (within 0.7 degrees of what was stored), brick by brick. "
            "Both are empty (0 rows) when the volume has none.")
        .def(
            "set_normals",
            [](PyVolume& self, nb::handle coords, nb::handle normals) {
                Volume& v = volumeOf(self);
                if (coords.is_none() && normals.is_none()) {
                    v.setNormals(nullptr);
                    return;
                }
                if (coords.is_none() || normals.is_none())
                    throw UsageError(
                        "set_normals: give both coords and normals, or neither (None, None) to remove them");
                const std::vector<Coord> at = coordsFrom(coords, "coords");
                size_t rows = 0;
                const std::vector<double> n = readTable(normals, "normals", {3}, Accept::Real, rows);
                if (rows != at.size())
                    throw UsageError(detail::concat("set_normals: ", at.size(), " coords but ", rows, " normals"));
                std::vector<NormalRecord> records(rows);
                for (size_t i = 0; i < rows; ++i) {
                    const DVec3 d(n[3 * i], n[3 * i + 1], n[3 * i + 2]);
                    const double len = glm::length(d);
                    if (!(len > 1e-12) || !std::isfinite(len))
                        throw UsageError(detail::concat("set_normals: normals row ", i, " (", d.x, ", ", d.y, ", ", d.z,
                                                        ") has no direction"));
                    const Coord& c = at[i];
                    if (v.getVoxel(checkedCoord(v, Int3(c.x, c.y, c.z), "coords")).isEmpty())
                        throw UsageError(detail::concat("set_normals: coords row ", i, " (", c.x, ", ", c.y, ", ", c.z,
                                                        ") is not an occupied voxel"));
                    records[i] = {c, encodeOctahedral(Vec3(d / len))};
                }
                v.setNormals(runReleased(0, [&] { return NormalField::build(std::move(records)); }));
            },
            nb::arg("coords").none(), nb::arg("normals").none(),
            "Replaces the stored normals: coords (K, 3) integer indices of occupied voxels, normals (K, 3) any "
            "length (normalised here, then kept as 16-bit octahedral codes; no contours).  Later rows win.  "
            "set_normals(None, None) removes them.  render(normals='stored') and the .mxo/.vxd/.svdag/.vdb files "
            "then carry them.")
        .def(
            "to_dense",
            [](const PyVolume& self, nb::handle dtype) -> nb::object {
                const Volume& v = volumeOf(self);
                std::string kind = nb::isinstance<nb::str>(dtype)
                                       ? nb::cast<std::string>(dtype)
                                       : nb::cast<std::string>(numpy().attr("dtype")(dtype).attr("name"));
                if (kind == "rgba") kind = "uint8";
                if (kind != "bool" && kind != "uint8")
                    throw UsageError("to_dense: dtype must be bool (occupancy) or uint8 (RGBA), got '" + kind + "'");
                const CoordBBox e = v.extent();
                const size_t nx = size_t(e.dim(0)), ny = size_t(e.dim(1)), nz = size_t(e.dim(2));
                const size_t channels = kind == "bool" ? 1 : 4;
                const double bytes = double(nx) * double(ny) * double(nz) * double(channels);
                MemoryBudget::process().require(uint64_t(bytes),
                                                detail::concat("to_dense: a ", nx, "x", ny, "x", nz, " array"));
                std::vector<uint8_t> out;
                {
                    const nb::gil_scoped_release released;
                    out.assign(nx * ny * nz * channels, 0);
                    v.forEachActive([&](const Coord& c, Rgba8 value) {
                        const size_t at =
                            ((size_t(c.x - e.min.x) * ny + size_t(c.y - e.min.y)) * nz + size_t(c.z - e.min.z)) *
                            channels;
                        if (channels == 1) {
                            out[at] = 1;
                        } else {
                            out[at] = value.r();
                            out[at + 1] = value.g();
                            out[at + 2] = value.b();
                            out[at + 3] = value.a();
                        }
                    });
                }
                if (channels == 1) {
                    // bool and uint8 share a layout: the bytes become a bool array as they are.
                    auto* owned = new std::vector<uint8_t>(std::move(out));
                    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<uint8_t>*>(p); });
                    const size_t shape[3] = {nx, ny, nz};
                    return nb::cast(
                        nb::ndarray<nb::numpy, bool>(reinterpret_cast<bool*>(owned->data()), 3, shape, owner));
                }
                return nb::cast(adoptArray(std::move(out), {nx, ny, nz, size_t(4)}));
            },
            nb::arg("dtype") = "bool",
            "The extent as a dense array indexed [x, y, z] (from extent's min): dtype=bool gives (X, Y, Z) "
            "occupancy, dtype=numpy.uint8 (or 'rgba') gives (X, Y, Z, 4) RGBA.  Checked against the memory budget "
            "first.")
        .def(
            "statistics", [](const PyVolume& v) { return toDict(volumeOf(v).statistics()); },
            "The backend's own statistics, as `vdbvox info` prints them (voxels, memory, nodes, ...).")
        .def(
            "get",
            [](const PyVolume& self, const Int3& at) -> nb::object {
                const Volume& v = volumeOf(self);
                const Rgba8 c = v.getVoxel(checkedCoord(v, at, "get"));
                if (c.isEmpty()) return nb::none();
                return nb::cast(std::make_tuple(int(c.r()), int(c.g()), int(c.b()), int(c.a())));
            },
            nb::arg("xyz"), "The (r, g, b, a) of the voxel at index xyz, or None when it is empty.")
        .def(
            "set",
            [](PyVolume& self, const Int3& at, const std::vector<double>& colour) {
                Volume& v = volumeOf(self);
                v.setVoxel(checkedCoord(v, at, "set"), colourFrom(colour, "color"));
            },
            nb::arg("xyz"), nb::arg("color") = std::vector<double>{200, 200, 200, 255},
            "Sets one voxel (alpha 0 erases it).  Index outside the extent: ValueError.")
        .def(
            "erase",
            [](PyVolume& self, nb::handle coords) {
                Volume& v = volumeOf(self);
                std::vector<Coord> list;
                if (nb::isinstance<nb::tuple>(coords) && nb::len(coords) == 3) {
                    list.push_back(checkedCoord(v, nb::cast<Int3>(coords), "erase"));
                } else {
                    list = coordsFrom(coords, "erase");
                    for (const Coord& c : list) checkedCoord(v, Int3(c.x, c.y, c.z), "erase");
                }
                const size_t before = size_t(v.activeVoxelCount());
                std::vector<VoxelRecord> records(list.size());
                for (size_t i = 0; i < list.size(); ++i) records[i] = {list[i], Rgba8()};
                runReleased(0, [&] {
                    v.insertBatch(records.data(), records.size());
                    return 0;
                });
                return before - size_t(v.activeVoxelCount());
            },
            nb::arg("coords"),
            "Empties the voxel at (x, y, z), or every row of a (K, 3) integer array; returns how many were occupied.")
        .def(
            "insert",
            [](PyVolume& self, nb::handle coords, nb::handle colors, const std::vector<double>& colour) {
                Volume& v = volumeOf(self);
                const std::vector<Coord> list = coordsFrom(coords, "coords");
                std::vector<Rgba8> colours;
                if (!colors.is_none()) colours = coloursFrom(colors, list.size(), "colors");
                const Rgba8 fill = colourFrom(colour, "color");
                std::vector<VoxelRecord> records(list.size());
                for (size_t i = 0; i < list.size(); ++i) {
                    checkedCoord(v, Int3(list[i].x, list[i].y, list[i].z), "coords");
                    records[i] = {list[i], colours.empty() ? fill : colours[i]};
                }
                runReleased(0, [&] {
                    v.insertBatch(records.data(), records.size());
                    v.activeVoxelCount();
                    return 0;
                });
            },
            nb::arg("coords"), nb::arg("colors") = nb::none(),
            nb::arg("color") = std::vector<double>{200, 200, 200, 255},
            "Sets many voxels at once: coords (K, 3) integers, colors (K, 3|4) uint8 or float 0..1 (default: color). "
            "Later rows win; alpha 0 erases.")
        .def(
            "convert",
            [](const PyVolume& self, const std::string& backend, int threads) {
                const Volume& v = volumeOf(self);
                const BackendEntry& target = backendNamed(backend);
                PyVolume out;
                out.volume = runReleased(threads, [&] {
                    MemoryBudget::process().require(target.estimateBytes(v.extent(), v.activeVoxelCount()),
                                                    "converting to the " + target.name + " backend");
                    auto c = convertVolume(v, target);
                    c->activeVoxelCount();
                    return c;
                });
                return out;
            },
            nb::arg("backend"), nb::arg("threads") = 0,
            "A copy in another backend ('octree', 'vdb', 'dense'): same extent, transform and voxels.")
        .def(
            "save",
            [](const PyVolume& self, nb::handle pathObj, std::optional<std::string> backend) {
                const Volume& v = volumeOf(self);
                const std::string path = pathText(pathObj);
                runReleased(0, [&] {
                    cli::requireOutputFile(path);
                    const BackendEntry& target = cli::outputBackend(path, backend.value_or(""));
                    Statistics stages;
                    const auto converted = cli::convertForOutput(v, target, MemoryBudget::process(), stages);
                    cli::writeVolumeFile(converted ? *converted : v, target, path, stages);
                    return 0;
                });
            },
            nb::arg("path"), nb::arg("backend") = nb::none(),
            "Writes the volume; the extension picks the format (.mxo .vdb .vxd .nvdb .binvox .vox), converting "
            "first when the format needs another backend.  Atomic: a temporary file renamed when complete, so a "
            "failure never leaves a half-written file.  Same bytes as `vdbvox convert` writes.");

    m.def("from_dense", &fromDense, nb::arg("array"), nb::arg("voxel_size") = 1.0,
          nb::arg("origin") = std::vector<double>{0.0, 0.0, 0.0}, nb::arg("backend") = "octree",
          nb::arg("color") = std::vector<double>{200, 200, 200, 255}, nb::arg("threads") = 0,
          "A Volume from a dense array indexed [x, y, z]: (X, Y, Z) of bool or numbers (non-zero = occupied, "
          "coloured `color`), or (X, Y, Z, 4) uint8 RGBA (alpha 0 = empty).  Any strides.");
    m.def("from_coords", &fromCoords, nb::arg("coords"), nb::arg("colors") = nb::none(), nb::arg("voxel_size") = 1.0,
          nb::arg("origin") = std::vector<double>{0.0, 0.0, 0.0}, nb::arg("backend") = "octree",
          nb::arg("extent") = nb::none(), nb::arg("color") = std::vector<double>{200, 200, 200, 255},
          nb::arg("threads") = 0,
          "A Volume from (K, 3) integer voxel indices and optional (K, 3|4) colours (uint8 or float 0..1).  The "
          "extent is the indices' bounding box unless extent=((x0, y0, z0), (x1, y1, z1)) (inclusive) is given.");
}

} // namespace vdbvox::python
