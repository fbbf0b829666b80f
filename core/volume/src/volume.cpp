// volume.cpp — default implementations of the host Volume interface.
#include "vdbvox/volume/volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/normal_field.h"

namespace vdbvox {

void Volume::insertBatch(const VoxelRecord* voxels, size_t count)
{
    for (size_t i = 0; i < count; ++i) setVoxel(voxels[i].coord, voxels[i].value);
}

void Volume::setNormals(std::shared_ptr<const NormalField> normals)
{
    // An empty field is no field: "has normals" means at least one.
    mNormals = normals && normals->count() > 0 ? std::move(normals) : nullptr;
}

WorldBox Volume::worldBounds() const
{
    const CoordBBox b = bounds();
    return transform().worldBox(b.empty() ? extent() : b);
}

Statistics Volume::statistics() const
{
    Statistics s;
    const CoordBBox b = bounds();
    s.add("backend", backendName());
    const uint64_t voxels = activeVoxelCount(); // first: completes deferred builds the memory figure sees
    const uint64_t bytes = memoryBytes();
    s.add("active_voxels", voxels);
    s.add("memory_bytes", bytes);
    s.add("bytes_per_active_voxel", voxels ? double(bytes) / double(voxels) : 0.0);
    // Stored normals beside the structure's own figures (not inside memory_bytes).
    if (mNormals) {
        s.add("stored_normals", mNormals->count());
        s.add("normal_bytes", uint64_t(mNormals->memoryBytes()));
        s.add("normal_bytes_per_normal", double(mNormals->memoryBytes()) / double(mNormals->count()));
        s.add("normal_contours", mNormals->contourCount()); // mesh voxels' slabs (views/normal_view.h)
    }
    s.add("voxel_size", transform().voxelSize());
    const CoordBBox e = extent();
    s.add("dims", std::vector<int64_t>{e.dim(0), e.dim(1), e.dim(2)});
    const DVec3 o = transform().origin();
    s.add("origin", std::vector<double>{o.x, o.y, o.z});
    // The voxel box of the active voxels (inclusive); absent when there are none.
    if (!b.empty()) {
        s.add("bounds_min", std::vector<int64_t>{b.min.x, b.min.y, b.min.z});
        s.add("bounds_max", std::vector<int64_t>{b.max.x, b.max.y, b.max.z});
    }
    return s;
}

} // namespace vdbvox
