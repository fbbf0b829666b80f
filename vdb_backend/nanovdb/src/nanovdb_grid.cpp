// nanovdb_grid.cpp — any volume's voxels into a NanoVDB grid by NanoVDB's
// GridBuilder (host; no OpenVDB).
#include "vdbvox/vdb/nanovdb_grid.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/volume.h"

#include <nanovdb/util/GridBuilder.h>
#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/HostBuffer.h>

namespace vdbvox {

struct NanoVdbGrid::Impl {
    nanovdb::GridHandle<nanovdb::HostBuffer> handle;
};

NanoVdbGrid::NanoVdbGrid() : mImpl(std::make_unique<Impl>()) {}
NanoVdbGrid::NanoVdbGrid(NanoVdbGrid&&) noexcept = default;
NanoVdbGrid& NanoVdbGrid::operator=(NanoVdbGrid&&) noexcept = default;
NanoVdbGrid::~NanoVdbGrid() = default;

NanoVdbGrid NanoVdbGrid::build(const Volume& volume)
{
    // Background 0 = empty, as in the vdb backend's grid; every voxel set is active.
    nanovdb::GridBuilder<int32_t> builder(0, nanovdb::GridClass::Unknown);
    auto acc = builder.getAccessor();
    volume.forEachActive(
        [&](const Coord& c, Rgba8 v) { acc.setValue(nanovdb::Coord(c.x, c.y, c.z), int32_t(v.packed())); });
    builder.setStats(nanovdb::StatsMode::BBox);
    builder.setChecksum(nanovdb::ChecksumMode::Disable);
    // Our voxel (i,j,k) spans [i, i+1)^3 in index space; NanoVDB's voxel ijk is
    // centred at its integer coordinate, so its world origin is half a voxel in.
    const Transform& xform = volume.transform();
    const DVec3 centre0 = xform.indexToWorld(DVec3(0.5));
    NanoVdbGrid grid;
    grid.mImpl->handle =
        builder.getHandle(xform.voxelSize(), nanovdb::Vec3d(centre0.x, centre0.y, centre0.z), "colour");
    const auto* g = grid.mImpl->handle.grid<int32_t>();
    VDBVOX_CHECK(g, "internal: NanoVDB's GridBuilder produced no int32 grid");
    grid.mView.grid = g;
    grid.mView.gridBytes = grid.mImpl->handle.size();
    grid.mView.activeBounds = volume.bounds();
    return grid;
}

} // namespace vdbvox
