// registry.h — backends found by name and by file, in the way OpenImageIO finds
// its format plugins: adding a backend is one registerBackend() call.
//
// Runs on: host.  global() registers the dense backend; the application adds
// the backends it links at start-up (tools/backends.cpp).  Look-ups after
// start-up are thread-safe (read-only).
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/volume/volume.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// Options for reading foreign files (ignored by formats that do not need them).
struct OpenOptions {
    std::string gridName;          ///< .vdb: grid to read ("" = first usable; "#N" = N-th)
    bool levelSetInterior = false; ///< .vdb level sets: fill the inside instead of the surface
    bool levelSetNormals = false;  ///< .vdb level sets: keep the SDF gradient as stored normals
    double densityScale = 0.0;     ///< .vdb fog: alpha = density x scale (0 = chosen from the densities)
};

struct BackendEntry {
    std::string name;                    ///< "--backend" value
    std::string description;             ///< one line for --help
    std::vector<std::string> extensions; ///< lower-case, with the dot: ".vxd"
    /// True when the file's first bytes are this backend's format (may be null).
    std::function<bool(const std::string& path)> canRead;
    /// An empty volume able to hold `extent`.
    std::function<std::unique_ptr<Volume>(const CoordBBox& extent, const Transform& xform)> create;
    /// Loads a file of this backend's format; throws vdbvox::Error.
    std::function<std::unique_ptr<Volume>(const std::string& path, const OpenOptions& options)> open;
    /// Upper estimate of the bytes create() + filling `expectedVoxels` will allocate.
    std::function<uint64_t(const CoordBBox& extent, uint64_t expectedVoxels)> estimateBytes;
    /// File formats that are not backends (.binvox) have no create(); they
    /// read into another backend and write any volume through `write`.
    std::function<void(const Volume& volume, const std::string& path)> write;
    /// The backend volumes of this entry are built in (`storage` by name; "" = itself).
    std::string storage;
    /// Optional: a copy of `source` built faster than voxel by voxel (the
    /// DAG from an octree's cells), or null to take the generic path.
    std::function<std::unique_ptr<Volume>(const Volume& source)> convertFrom;
};

class BackendRegistry {
public:
    /// The process-wide registry, with the built-in backends registered.
    static BackendRegistry& global();

    /// Adds a backend; a name already present is replaced.
    void add(BackendEntry entry);
    const BackendEntry* byName(const std::string& name) const;
    /// The backend whose extension matches `path` (case-insensitive), or nullptr.
    const BackendEntry* byExtension(const std::string& path) const;
    /// The backend that reads `path`: content sniffing first, then the extension.
    const BackendEntry* forFile(const std::string& path) const;
    /// byName, throwing a UsageError that lists the known names when absent.
    const BackendEntry& require(const std::string& name) const;
    std::vector<std::string> names() const;
    /// Every file extension some entry reads, in registration order (".vxd", ...).
    std::vector<std::string> extensions() const;

    /// Opens `path` with the backend that reads it; throws with the list of formats otherwise.
    std::unique_ptr<Volume> open(const std::string& path, const OpenOptions& options = {}) const;

private:
    std::vector<BackendEntry> mEntries;
};

/// A file format that is not a backend, as a registry entry: read with
/// `read(path, storage)` into the backend named `storage` (its storage
/// backend; dense when that one is not registered), written from any volume
/// by `write`.  `stagingBytes(extent)` is what reading or writing stages
/// beside the storage backend's own estimate (0 when null).
BackendEntry fileFormatEntry(
    std::string name, std::string description, std::string extension,
    std::function<bool(const std::string& path)> canRead,
    std::function<std::unique_ptr<Volume>(const std::string& path, const BackendEntry& storage)> read,
    std::function<void(const Volume& volume, const std::string& path)> write, std::string storage = "octree",
    std::function<uint64_t(const CoordBBox& extent)> stagingBytes = nullptr);

/// A copy of `source` in the backend `target` (same extent, transform and voxels).
std::unique_ptr<Volume> convertVolume(const Volume& source, const BackendEntry& target);

/// The backend that holds volumes for `entry` (itself, or its storage backend
/// for pure file formats).
const BackendEntry& storageBackend(const BackendEntry& entry);
/// Saves `volume` to `path` in the format `entry` names (its writer, or the
/// volume's own save()).
void saveAs(const BackendEntry& entry, const Volume& volume, const std::string& path);

} // namespace vdbvox
