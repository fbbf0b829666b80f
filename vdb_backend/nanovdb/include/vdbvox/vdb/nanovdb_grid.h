// vdb/nanovdb_grid.h — a NanoVDB grid of any volume's voxels, built without
// OpenVDB.
//
// Runs on: host.  The vdb backend makes its render view by converting its
// OpenVDB tree (OpenToNanoVDB).  This builds the same kind of grid — int32
// values holding the packed RGBA8 voxels, active where alpha > 0, leaves
// where there are voxels — with NanoVDB's own header-only GridBuilder, so a
// program that must run where OpenVDB is absent (the GPU benchmark on a bare
// device machine, scripts/device-check.sh) can still render through the
// NanoVDB view.  Thread-compatible; the grid is immutable once built.
#pragma once

#include "vdbvox/views/nanovdb_view.h"

#include <cstdint>
#include <memory>

namespace vdbvox {

class Volume;

class NanoVdbGrid {
public:
    /// The grid of every active voxel of `volume`, with its transform.
    static NanoVdbGrid build(const Volume& volume);

    NanoVdbGrid(NanoVdbGrid&&) noexcept;
    NanoVdbGrid& operator=(NanoVdbGrid&&) noexcept;
    ~NanoVdbGrid();

    /// The render view; valid while this object lives.
    NanoVdbView view() const { return mView; }
    uint64_t bytes() const { return mView.gridBytes; }

private:
    NanoVdbGrid();
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    NanoVdbView mView;
};

} // namespace vdbvox
