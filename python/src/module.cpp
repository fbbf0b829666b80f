// module.cpp — the extension module vdbvox._vdbvox: how vdbvox's errors
// become Python exceptions, and the helpers the binding files share
// (bindings.h).  Runs on: host, inside the CPython process.
//
// Errors keep the CLI's sentences and map by what went wrong:
//   vdbvox::UsageError, vdbvox::Error  -> ValueError (bad arguments, bad file content)
//   vdbvox::FileError                  -> OSError (FileNotFoundError for a missing file or folder)
//   vdbvox::MemoryLimitError, bad_alloc -> MemoryError
//   vdbvox::Interrupted                -> KeyboardInterrupt (Ctrl-C during a long call)
#include "bindings.h"

#include "backends.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"

#include <nanobind/stl/string.h>

#include <cmath>
#include <cstdio>
#include <new>

namespace vdbvox::python {

nb::module_ numpy()
{
    static nb::module_* module = new nb::module_(nb::module_::import_("numpy")); // never freed: lives as long as Python
    return *module;
}

nb::dict toDict(const Statistics& stats)
{
    nb::dict out;
    for (const Statistics::Entry& e : stats.entries()) {
        nb::object value = std::visit(
            [](const auto& v) -> nb::object {
                using T = std::decay_t<decltype(v)>;
                if constexpr (std::is_same_v<T, std::vector<int64_t>> || std::is_same_v<T, std::vector<double>>) {
                    nb::list items;
                    for (auto x : v) items.append(nb::cast(x));
                    return nb::tuple(items);
                } else {
                    return nb::cast(v);
                }
            },
            e.value);
        out[e.key.c_str()] = value;
    }
    return out;
}

const BackendEntry& backendNamed(const std::string& name)
{
    const BackendEntry& entry = BackendRegistry::global().require(name);
    if (!entry.create)
        throw UsageError("'" + name + "' is a file format, not a backend: build the volume in " +
                         storageBackend(entry).name + " (or vdb, dense) and save it to a ." + name + " file");
    return entry;
}

std::string pathText(nb::handle path)
{
    return nb::cast<std::string>(nb::module_::import_("os").attr("fspath")(path));
}

std::string numbersText(const std::vector<double>& values)
{
    std::string out;
    char buf[40];
    for (double v : values) {
        std::snprintf(buf, sizeof buf, "%.17g", v); // 17 digits: the text parses back to the same double
        out += (out.empty() ? "" : ",") + std::string(buf);
    }
    return out;
}

namespace {

const char* acceptedText(Accept accept)
{
    switch (accept) {
    case Accept::Real: return "float32 or float64";
    case Accept::Integer: return "an integer dtype (int32, int64, ...)";
    case Accept::Byte: return "uint8";
    case Accept::Colour: return "integers (0..255) or floats (0..1)";
    }
    return "";
}

std::string shapeText(const nb::ndarray<nb::ro, nb::device::cpu>& a)
{
    std::string s = "(";
    for (size_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

template <class T>
void readAll(const nb::ndarray<nb::ro, nb::device::cpu>& a, size_t rows, size_t cols, std::vector<double>& out)
{
    const T* base = static_cast<const T*>(a.data());
    const int64_t rowStride = a.stride(0), colStride = a.ndim() > 1 ? a.stride(1) : 1;
    for (size_t r = 0; r < rows; ++r)
        for (size_t c = 0; c < cols; ++c)
            out[r * cols + c] = double(base[int64_t(r) * rowStride + int64_t(c) * colStride]);
}

} // namespace

std::vector<double> readTable(nb::handle object, const char* what, std::initializer_list<size_t> columns, Accept accept,
                              size_t& rows, size_t* columnsGot)
{
    std::string expectedShape;
    for (size_t c : columns) expectedShape += (expectedShape.empty() ? "(N, " : " or (N, ") + std::to_string(c) + ")";
    nb::object array = numpy().attr("asarray")(object);
    const std::string dtypeName = nb::cast<std::string>(array.attr("dtype").attr("name"));
    nb::ndarray<nb::ro, nb::device::cpu> a;
    if (!nb::try_cast(array, a))
        throw UsageError(detail::concat(what, ": expected a ", acceptedText(accept), " array of shape ", expectedShape,
                                        ", got an array of dtype ", dtypeName, " that NumPy cannot hand over"));
    const std::string got = detail::concat("an array of dtype ", dtypeName, " and shape ", shapeText(a));
    bool columnsOk = false;
    for (size_t c : columns) columnsOk = columnsOk || (a.ndim() == 2 && a.shape(1) == c);
    if (!columnsOk)
        throw UsageError(detail::concat(what, ": expected shape ", expectedShape, " (one row per item), got ", got));
    const nb::dlpack::dtype dt = a.dtype();
    const auto code = nb::dlpack::dtype_code(dt.code);
    const bool isFloat = code == nb::dlpack::dtype_code::Float;
    const bool isInt = code == nb::dlpack::dtype_code::Int || code == nb::dlpack::dtype_code::UInt;
    const bool ok = accept == Accept::Real      ? isFloat && (dt.bits == 32 || dt.bits == 64)
                    : accept == Accept::Integer ? isInt
                    : accept == Accept::Byte    ? code == nb::dlpack::dtype_code::UInt && dt.bits == 8
                                                : isInt || (isFloat && (dt.bits == 32 || dt.bits == 64));
    if (!ok)
        throw UsageError(detail::concat(what, ": expected ", acceptedText(accept), ", got ", got,
                                        accept == Accept::Real && isInt ? " (convert with .astype(numpy.float64))"
                                        : accept == Accept::Integer && isFloat
                                            ? " (indices must be whole numbers: .astype(numpy.int64))"
                                            : ""));
    rows = a.shape(0);
    const size_t cols = a.shape(1);
    if (columnsGot) *columnsGot = cols;
    std::vector<double> out(rows * cols);
    if (isFloat && dt.bits == 32) readAll<float>(a, rows, cols, out);
    else if (isFloat) readAll<double>(a, rows, cols, out);
    else if (code == nb::dlpack::dtype_code::UInt) {
        switch (dt.bits) {
        case 8: readAll<uint8_t>(a, rows, cols, out); break;
        case 16: readAll<uint16_t>(a, rows, cols, out); break;
        case 32: readAll<uint32_t>(a, rows, cols, out); break;
        default: readAll<uint64_t>(a, rows, cols, out); break;
        }
    } else {
        switch (dt.bits) {
        case 8: readAll<int8_t>(a, rows, cols, out); break;
        case 16: readAll<int16_t>(a, rows, cols, out); break;
        case 32: readAll<int32_t>(a, rows, cols, out); break;
        default: readAll<int64_t>(a, rows, cols, out); break;
        }
    }
    if (accept == Accept::Real)
        for (size_t i = 0; i < out.size(); ++i)
            if (!std::isfinite(out[i]))
                throw UsageError(detail::concat(what, "[", i / cols, ", ", i % cols, "] is ", out[i],
                                                ": every value must be finite"));
    return out;
}

} // namespace vdbvox::python

NB_MODULE(_vdbvox, m)
{
    using namespace vdbvox;
    m.doc() = "vdbvox's C++ core: volumes, voxelization, generation, rendering (see the vdbvox package)";
    registerAllBackends();
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const Interrupted& e) {
            PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
        } catch (const FileError& e) {
            PyErr_SetString(e.kind() == FileError::Kind::NotFound ? PyExc_FileNotFoundError : PyExc_OSError, e.what());
        } catch (const MemoryLimitError& e) {
            PyErr_SetString(PyExc_MemoryError, e.what());
        } catch (const Error& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const std::bad_alloc&) {
            PyErr_SetString(PyExc_MemoryError, "out of memory (an allocation failed); lower the resolution");
        }
    });
    m.attr("__version__") = VDBVOX_VERSION;
    python::bindVolume(m);
    python::bindConvert(m);
    python::bindVoxelize(m);
    python::bindRender(m);
    python::bindBatch(m);
}
