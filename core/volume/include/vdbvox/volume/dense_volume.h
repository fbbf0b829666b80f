// dense_volume.h — the dense baseline backend (the thesis's Volume class).
//
// Runs on: host.  One contiguous array of packed RGBA8 voxels, x fastest.
// Thread safety: as Volume; setVoxel on distinct voxels from different threads
// is NOT safe because the active count and bounds are shared.
// File format .vxd: see docs/FORMATS.md (magic, version, dimensions,
// transform, checksummed payload).
#pragma once

#include "vdbvox/volume/volume.h"

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vdbvox {

class DenseVolume final : public Volume {
public:
    static constexpr const char* kName = "dense";
    static constexpr const char* kExtension = ".vxd";

    /// A volume of the given extent, all voxels empty.  Throws if the extent is
    /// empty or its voxel count does not fit in memory addressing.
    DenseVolume(const CoordBBox& extent, const Transform& xform);

    const char* backendName() const override { return kName; }
    CoordBBox extent() const override { return mExtent; }
    CoordBBox bounds() const override;
    uint64_t activeVoxelCount() const override { return mActiveCount; }
    Rgba8 getVoxel(const Coord& c) const override;
    void setVoxel(const Coord& c, Rgba8 value) override;
    void insertBatch(const VoxelRecord* voxels, size_t count) override;
    void forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const override;
    size_t memoryBytes() const override { return mVoxels.size() * sizeof(uint32_t); }
    Statistics statistics() const override;
    void save(const std::string& path) const override;
    VolumeView view() const override;

    static std::unique_ptr<DenseVolume> load(const std::string& path);
    /// True when the file starts with the .vxd magic.
    static bool isDenseFile(const std::string& path);
    /// Bytes a volume of `extent` allocates.
    static uint64_t estimateBytes(const CoordBBox& extent);

private:
    size_t indexOf(const Coord& c) const
    {
        return (size_t(c.z - mExtent.min.z) * size_t(mExtent.dim(1)) + size_t(c.y - mExtent.min.y)) *
                   size_t(mExtent.dim(0)) +
               size_t(c.x - mExtent.min.x);
    }
    void recount();
    /// The bounds of the set voxels, from the array.
    CoordBBox scanBounds() const;

    CoordBBox mExtent;
    std::vector<uint32_t> mVoxels;
    uint64_t mActiveCount = 0;
    // Tight bounds are recomputed lazily after an erase may have shrunk them;
    // the mutex makes that safe under concurrent const calls.
    mutable std::mutex mBoundsMutex;
    mutable CoordBBox mBounds;
    mutable bool mBoundsStale = false;
};

} // namespace vdbvox
