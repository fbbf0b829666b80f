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
#include "vdbvox/base/mapped_file.h"

#include <memory>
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
    size_t memoryBytes() const override { return size_t(mCount) * sizeof(uint32_t); }
    Statistics statistics() const override;
    void save(const std::string& path) const override;
    VolumeView view() const override;

    /// Reads a .vxd.  With Mode::Map (the default) the voxels stay in the
    /// file's mapping, copied only on the first edit (or when the file
    /// holds voxels of alpha 0 to normalise).
    static std::unique_ptr<DenseVolume> load(const std::string& path, MappedFile::Mode mode = MappedFile::Mode::Map);
    /// True while the voxels are read from the file's mapping.
    bool isMapped() const { return mMapped != nullptr; }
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
    struct NoVoxels {};
    DenseVolume(const CoordBBox& extent, const Transform& xform, NoVoxels);
    const uint32_t* voxels() const { return mMapped ? mMapped : mVoxels.data(); }
    /// The array to write: a mapped volume copies its voxels first.
    uint32_t* writable();
    void recount();
    /// The bounds of the set voxels, from the array.
    CoordBBox scanBounds() const;

    CoordBBox mExtent;
    std::vector<uint32_t> mVoxels;              ///< the voxels, unless mapped
    std::shared_ptr<const MappedFile> mMapping; ///< the loaded file, while read from it
    const uint32_t* mMapped = nullptr;          ///< its voxels
    uint64_t mCount = 0;                        ///< voxels of the extent
    uint64_t mActiveCount = 0;
    // Tight bounds are recomputed lazily after an erase may have shrunk them;
    // the mutex makes that safe under concurrent const calls.
    mutable std::mutex mBoundsMutex;
    mutable CoordBBox mBounds;
    mutable bool mBoundsStale = false;
};

} // namespace vdbvox
