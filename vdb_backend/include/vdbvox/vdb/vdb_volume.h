// vdb_volume.h — the OpenVDB backend: voxels in an OpenVDB tree, rendered
// through a NanoVDB copy of it.
//
// Runs on: host.  This header includes no OpenVDB header (the tree lives behind
// a pointer to an implementation), so only vdb_backend's own sources pay for
// OpenVDB's compile time.
// Storage: an openvdb::Int32Grid named "colour" whose values are the packed
// RGBA8 bit pattern (docs/ARCHITECTURE.md says why), background 0, active =
// non-empty; saved files carry a float "density" grid (alpha) beside it for
// Houdini and Blender.  The NanoVDB view is rebuilt lazily after edits.
// Thread safety: as Volume; const methods may rebuild the NanoVDB view,
// guarded by an internal mutex.
#pragma once

#include "vdbvox/volume/volume.h"

#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// How foreign .vdb grids become voxels.
struct VdbImportOptions {
    std::string gridName;          ///< "" = the first usable grid; "#N" = the N-th grid (0-based)
    bool levelSetInterior = false; ///< level sets: fill the inside instead of the surface band
    /// Level sets: keep each band voxel's SDF gradient as its stored normal
    /// (interior voxels away from the surface get none).
    bool levelSetNormals = false;
    Rgba8 colour = Rgba8(200, 200, 200, 255); ///< colour for fog and level-set voxels (alpha from density for fog)
    /// Fog: alpha = density x this (0: chosen from the grid's range — 1, or
    /// 1 / the largest density when densities exceed 1 — and reported).
    double densityScale = 0.0;
};

class VdbVolume final : public Volume {
public:
    static constexpr const char* kName = "vdb";
    static constexpr const char* kExtension = ".vdb";

    VdbVolume(const CoordBBox& extent, const Transform& xform);
    ~VdbVolume() override;

    const char* backendName() const override { return kName; }
    CoordBBox extent() const override;
    CoordBBox bounds() const override;
    uint64_t activeVoxelCount() const override;
    Rgba8 getVoxel(const Coord& c) const override;
    void setVoxel(const Coord& c, Rgba8 value) override;
    void insertBatch(const VoxelRecord* voxels, size_t count) override;
    void forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const override;
    size_t memoryBytes() const override;
    Statistics statistics() const override;
    void save(const std::string& path) const override;
    VolumeView view() const override;

    /// Writes the NanoVDB grid (.nvdb) the renderer uses; atomic.
    void saveNanoVdb(const std::string& path) const;
    /// Bytes of the NanoVDB grid buffer.
    size_t nanoVdbBytes() const;
    /// Nodes per tree level, leaf first: {leaf, lower internal, upper internal, root tiles}.
    std::vector<uint64_t> nodeCounts() const;

    /// Reads a .vdb file: our own grids directly, foreign fog volumes and
    /// level sets through `options`.  Throws vdbvox::Error naming the file and
    /// grid for anything it cannot use (point data, vector grids, non-uniform
    /// voxels, missing grid names — listing the names present).
    static std::unique_ptr<VdbVolume> load(const std::string& path, const VdbImportOptions& options = {});
    static bool isVdbFile(const std::string& path);
    /// Reads an .nvdb written by saveNanoVdb (an int32 grid of packed RGBA8;
    /// NanoVDB files carry no metadata, so other int32 grids read the same
    /// way, and float grids import as fog).  The checksum is verified.
    static std::unique_ptr<VdbVolume> loadNanoVdb(const std::string& path);
    static bool isNanoVdbFile(const std::string& path);
    static uint64_t estimateBytes(const CoordBBox& extent, uint64_t expectedVoxels);

    struct Impl;

private:
    explicit VdbVolume(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

class BackendRegistry;
/// Adds the "vdb" backend (.vdb) to `registry`.
void registerVdbBackend(BackendRegistry& registry);

} // namespace vdbvox
