// registry.cpp — the backend registry (host).
#include "vdbvox/volume/registry.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/dense_volume.h"

#include <algorithm>
#include <cstdio>
#include <cctype>
#include <filesystem>

namespace vdbvox {

namespace {

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

BackendEntry denseEntry()
{
    BackendEntry e;
    e.name = DenseVolume::kName;
    e.description = "one contiguous RGBA8 array (the baseline; memory grows with the cube)";
    e.extensions = {DenseVolume::kExtension};
    e.canRead = &DenseVolume::isDenseFile;
    e.create = [](const CoordBBox& extent, const Transform& xform) -> std::unique_ptr<Volume> {
        return std::make_unique<DenseVolume>(extent, xform);
    };
    e.open = [](const std::string& path, const OpenOptions&) -> std::unique_ptr<Volume> {
        return DenseVolume::load(path);
    };
    e.estimateBytes = [](const CoordBBox& extent, uint64_t) { return DenseVolume::estimateBytes(extent); };
    return e;
}

} // namespace

BackendRegistry& BackendRegistry::global()
{
    static BackendRegistry registry = [] {
        BackendRegistry r;
        r.add(denseEntry());
        return r;
    }();
    return registry;
}

const BackendEntry& storageBackend(const BackendEntry& entry)
{
    if (entry.create) return entry;
    const BackendEntry* s = BackendRegistry::global().byName(entry.storage);
    if (s && s->create) return *s;
    return BackendRegistry::global().require(DenseVolume::kName);
}

void saveAs(const BackendEntry& entry, const Volume& volume, const std::string& path)
{
    // Pure file formats (.binvox, .vox, .nvdb) have no place for stored
    // normals; the backends' own files (.vxd, .mxo, .svdag, .vdb) keep them.
    if (entry.write && volume.normals())
        std::fprintf(stderr,
                     "vdbvox: note: %s: %s files cannot hold stored normals; the %llu normals were left out "
                     "(.vxd, .mxo, .svdag and .vdb keep them)\n",
                     path.c_str(), entry.name.c_str(), static_cast<unsigned long long>(volume.normals()->count()));
    if (entry.write) entry.write(volume, path);
    else volume.save(path);
}

void BackendRegistry::add(BackendEntry entry)
{
    for (auto& e : entry.extensions) e = lower(e);
    for (auto& existing : mEntries) {
        if (existing.name == entry.name) {
            existing = std::move(entry);
            return;
        }
    }
    mEntries.push_back(std::move(entry));
}

const BackendEntry* BackendRegistry::byName(const std::string& name) const
{
    for (const auto& e : mEntries)
        if (e.name == name) return &e;
    return nullptr;
}

const BackendEntry* BackendRegistry::byExtension(const std::string& path) const
{
    const std::string ext = lowerExtension(path);
    if (ext.empty()) return nullptr;
    for (const auto& e : mEntries)
        if (std::find(e.extensions.begin(), e.extensions.end(), ext) != e.extensions.end()) return &e;
    return nullptr;
}

const BackendEntry* BackendRegistry::forFile(const std::string& path) const
{
    for (const auto& e : mEntries)
        if (e.canRead && e.canRead(path)) return &e;
    return byExtension(path);
}

std::vector<std::string> BackendRegistry::names() const
{
    std::vector<std::string> out;
    for (const auto& e : mEntries)
        if (e.create) out.push_back(e.name); // backends, not pure file formats
    return out;
}

namespace {
std::string joinNames(const std::vector<std::string>& names)
{
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
    return s;
}
} // namespace

const BackendEntry& BackendRegistry::require(const std::string& name) const
{
    const BackendEntry* e = byName(name);
    if (!e) throw UsageError("unknown backend '" + name + "' (known: " + joinNames(names()) + ")");
    return *e;
}

std::unique_ptr<Volume> BackendRegistry::open(const std::string& path, const OpenOptions& options) const
{
    std::error_code ec;
    VDBVOX_CHECK(std::filesystem::exists(path, ec), path, ": no such file");
    if (std::filesystem::is_directory(path, ec))
        throw Error(path + ": is a folder, expected a voxel file (" + joinNames(extensions()) + ")");
    const BackendEntry* e = forFile(path);
    if (!e || !e->open)
        throw Error(path + ": not a voxel file any backend reads (known formats: " + joinNames(extensions()) + ")");
    return e->open(path, options);
}

std::vector<std::string> BackendRegistry::extensions() const
{
    std::vector<std::string> out;
    for (const auto& entry : mEntries)
        for (const auto& x : entry.extensions)
            if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
    return out;
}

BackendEntry fileFormatEntry(
    std::string name, std::string description, std::string extension,
    std::function<bool(const std::string& path)> canRead,
    std::function<std::unique_ptr<Volume>(const std::string& path, const BackendEntry& storage)> read,
    std::function<void(const Volume& volume, const std::string& path)> write, std::string storage,
    std::function<uint64_t(const CoordBBox& extent)> stagingBytes)
{
    BackendEntry e;
    e.name = name;
    e.description = std::move(description);
    e.extensions = {std::move(extension)};
    e.canRead = std::move(canRead);
    e.storage = std::move(storage);
    // The storage backend is looked up when a file is read, not now: it may
    // be registered after this entry.
    e.open = [name, read = std::move(read)](const std::string& path, const OpenOptions&) {
        return read(path, storageBackend(*BackendRegistry::global().byName(name)));
    };
    e.estimateBytes = [name, stagingBytes = std::move(stagingBytes)](const CoordBBox& extent, uint64_t voxels) {
        return storageBackend(*BackendRegistry::global().byName(name)).estimateBytes(extent, voxels) +
               (stagingBytes ? stagingBytes(extent) : 0);
    };
    e.write = std::move(write);
    return e;
}

std::unique_ptr<Volume> convertVolume(const Volume& source, const BackendEntry& target)
{
    const BackendEntry& storage = storageBackend(target);
    if (storage.convertFrom)
        if (auto fast = storage.convertFrom(source)) return fast;
    auto out = storage.create(source.extent(), source.transform());
    // Stream in bounded batches so a large volume is not staged twice.
    constexpr size_t kBatch = size_t(1) << 16;
    std::vector<VoxelRecord> batch;
    batch.reserve(kBatch);
    source.forEachActive([&](const Coord& c, Rgba8 v) {
        batch.push_back({c, v});
        if (batch.size() == kBatch) {
            out->insertBatch(batch.data(), batch.size());
            batch.clear();
        }
    });
    out->insertBatch(batch.data(), batch.size());
    out->setNormals(source.normals()); // immutable: shared, not copied
    return out;
}

} // namespace vdbvox
