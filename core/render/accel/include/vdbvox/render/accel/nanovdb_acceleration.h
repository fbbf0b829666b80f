// render/accel/nanovdb_acceleration.h — what the NanoVDB view offers the
// render acceleration: skip-grid occupancy from its own walker.
//
// Runs on: host.  One cellAt() per 8^3 cube, whole empty nodes and tiles
// marked in one go (walker_occupancy.h); cubes align to NanoVDB's absolute
// node grid.  The skip grid then feeds the start-depth map.  Its frame data
// is a table of the active bounds' 8^3 cubes (5 bytes each: a leaf's index
// or the value of the tile around the cube), through which first-hit and
// shadow rays take the brick DDA over NanoVDB's leaves (views/nanovdb_view.h);
// capped as the octree's cube table is.
#pragma once

#include "vdbvox/render/accel/view_acceleration.h"
#include "vdbvox/views/nanovdb_view.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace vdbvox {

/// The start-depth map's refinement from the leaves: a cube that is a leaf
/// is splatted by its active voxels (as the octree's bricks refine it).  Relies on what every
/// NanoVDB grid we make holds: a voxel is active exactly where its colour is
/// not 0 (inactive voxels hold the background, 0).
class NanoVdbLeafRefinement final : public CubeRefinement {
public:
    explicit NanoVdbLeafRefinement(const NanoVdbView& view) : mView(view) {}
    /// Whether the view's cube table covers exactly the grid's cubes.
    static bool covers(const SkipGridView& grid, const NanoVdbView& view);
    Answer refine(int64_t index, uint64_t words[8]) const override;

private:
    NanoVdbView mView;
};

template <>
struct ViewAcceleration<NanoVdbView> : NoViewAcceleration {
    struct ContentData {
        std::vector<uint8_t> kind;
        std::vector<uint32_t> value;
        int32_t origin[3] = {0, 0, 0};
        int32_t dims[3] = {0, 0, 0};
        uint64_t bytes() const { return kind.size() + value.size() * sizeof(uint32_t); }
    };
    /// Most cubes a table gets (20 MiB, the octree's cap): beyond it the
    /// build costs more than it saves.
    static constexpr int64_t kMaxCubes = int64_t(1) << 22;
    static SkipGrid buildSkipGrid(const NanoVdbView& view, bool distances);
    /// The cube table.
    static ContentData build(const NanoVdbView& view);
    static void attach(NanoVdbView& view, const ContentData& data);
    /// The leaf refinement where the cube table lies on the grid's cubes.
    static std::unique_ptr<CubeRefinement> refinement(const NanoVdbView& view, const SkipGridView& grid);
    static uint64_t contentStamp(const NanoVdbView& view) { return view.contentStamp; }
};

} // namespace vdbvox
