// bindings.h — what the Python module's binding files share: the Volume as
// Python holds it, the GIL/Ctrl-C/thread-limit wrapper every long call runs
// in, NumPy arrays handed over without copies, and input arrays of any
// accepted dtype and stride read into C++ vectors.  Runs on: host, inside
// the CPython process (the extension vdbvox._vdbvox).
#pragma once

#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/volume/volume.h"

#include "cli_util.h"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace nb = nanobind;

namespace vdbvox {
class Image;
struct BackendEntry;
struct Mesh;
} // namespace vdbvox

namespace vdbvox::python {

/// A volume as Python holds it: the backend volume, and the stages of the
/// call that made it (timings, the solid method and why) for Volume.stages.
struct PyVolume {
    std::unique_ptr<Volume> volume;
    Statistics stages;
};

/// Runs `work` as every long call does: the GIL released (other Python
/// threads run meanwhile), our SIGINT handler installed for the duration so
/// Ctrl-C unwinds the work as vdbvox::Interrupted (KeyboardInterrupt in
/// Python) instead of waiting for it, and TBB capped to `threads` workers
/// when > 0.  Nothing inside may touch a Python object.
template <class Work>
decltype(auto) runReleased(int threads, Work&& work)
{
    const ScopedInterruptHandler ctrlC;
    const nb::gil_scoped_release released;
    const cli::ThreadLimit limit(threads);
    return work();
}

/// Statistics as a dict: numbers, text, booleans, tuples for lists.
nb::dict toDict(const Statistics& stats);

/// A NumPy array that owns `values` (moved to the heap, freed with the
/// array): no copy.  `shape` must multiply to values.size().
template <class T, size_t N>
nb::ndarray<nb::numpy, T> adoptArray(std::vector<T>&& values, const size_t (&shape)[N])
{
    auto* owned = new std::vector<T>(std::move(values));
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(owned->data(), N, shape, owner);
}

/// The element kinds an input array may have.
enum class Accept { Real, Integer, Byte, Colour };

/// An input array read as doubles, row-major: anything numpy.asarray takes
/// (lists too; any strides), with `columns` columns (one of them when the
/// list has two, as for colours: 3 or 4).  `what` names the argument in
/// errors, which say the shape and dtype expected and got.  `rows` receives
/// the row count; `columnsGot` the column count read.
std::vector<double> readTable(nb::handle array, const char* what, std::initializer_list<size_t> columns, Accept accept,
                              size_t& rows, size_t* columnsGot = nullptr);

/// An image handed to NumPy as (H, W, 4) float32, row 0 at the top (no copy).
nb::ndarray<nb::numpy, float> toImageArray(Image&& image);

/// The numpy module (imported once).
nb::module_ numpy();

/// Registers each part of the module (py_*.cpp).
void bindVolume(nb::module_& m);
void bindConvert(nb::module_& m);
void bindVoxelize(nb::module_& m);
void bindRender(nb::module_& m);
void bindBatch(nb::module_& m);

/// The backend named `name` ("octree", "vdb", "dense"); a pure file format
/// (binvox, vox) is refused, naming the backend to build in instead.
const BackendEntry& backendNamed(const std::string& name);

/// Whether `x` is read_mesh()'s (vertices, faces): a tuple of two 2-D arrays.
/// (Two points of a cloud are two rows of one array, never two arrays.)
bool isMeshPair(nb::handle x);

/// A Mesh from arrays, from one object with .vertices and .faces (a
/// trimesh.Trimesh) or from read_mesh()'s pair: vertices (N, 3) real, faces
/// (M, 3) integer indices (None: a point cloud), per-vertex colours, normals,
/// uvs with a texture (each may be None), checked as a file would be (indices
/// in range; faces that repeat an index dropped and counted, as the readers do).
Mesh meshFromArrays(nb::handle vertices, nb::handle faces, nb::handle colors, nb::handle normals, nb::handle uvs,
                    nb::handle texture);

/// A path argument (str or any os.PathLike) as text.
std::string pathText(nb::handle path);

/// "x,y,z" text with every digit a double needs, for the CLI's parsers.
std::string numbersText(const std::vector<double>& values);

} // namespace vdbvox::python
