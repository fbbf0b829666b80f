// render/accel/octree_acceleration.h — the octree view's render
// acceleration: voxel occupancy bricks below level 3, a cube table above it,
// and its answers to the skip grid and the start-depth map.
//
// Runs on: host.  OctreeBricks flattens the bottom three levels of the MX
// octree: for every level-3 node, the 512-bit occupancy of its 8^3 voxels.
// Walks for first-hit and shadow rays then stop at level 3 and cross the node
// with the dense DDA and one bit test per voxel instead of a descent and a
// cell step per empty cell; colours still come from the octree
// (OctreeView::brickColour).  OctreeCubeTable answers the levels above 3 in
// one load per 8^3 cube.  The octree is unchanged: both are derived data (64
// bytes per level-3 node, 5 bytes per cube), built once per content and kept
// between frames (acceleration_cache.h), and both are capped where building
// them for a one-off frame costs more than it saves (docs/ARCHITECTURE.md,
// "Render acceleration").  Owners here; their device views
// (OctreeBricksView, OctreeCubeTableView) are in views/octree_view.h.
#pragma once

#include "vdbvox/render/accel/view_acceleration.h"
#include "vdbvox/views/octree_view.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace vdbvox {

/// The occupancy bricks of every level-3 node of a view, in node order.
class OctreeBricks {
public:
    OctreeBricks() = default;
    /// Empty (disabled) when the tree has no level 3 (depth < 3, empty, or
    /// one uniform root) or more than kMaxNodes level-3 nodes.
    static OctreeBricks build(const OctreeView& view);
    bool enabled() const { return !mMasks.empty(); }
    /// The device view; valid while this object lives and is not moved.
    OctreeBricksView view() const;
    size_t bytes() const { return mMasks.size() * sizeof(uint64_t); }
    /// Most level-3 nodes that get bricks (8 MiB of masks): more cost more
    /// to build than they save.
    static constexpr uint32_t kMaxNodes = uint32_t(1) << 17;

private:
    std::vector<uint64_t> mMasks; ///< kOctreeBrickWords per node
};

/// The octree above level 3 as a dense table of its cubes, over the active
/// bounds plus one cube around them.
class OctreeCubeTable {
public:
    OctreeCubeTable() = default;
    /// Empty (disabled) for trees of depth <= 3, empty trees, a uniform root,
    /// or bounds of more than kMaxCubes cubes.
    static OctreeCubeTable build(const OctreeView& view);
    bool enabled() const { return !mKind.empty(); }
    /// The device view; valid while this object lives and is not moved.
    OctreeCubeTableView view() const;
    size_t bytes() const { return mKind.size() + mValue.size() * sizeof(uint32_t); }
    /// 5 bytes each: 20 MiB.  Beyond it (bounds over ~1300^3) building the
    /// table for a one-off frame costs more than it saves.
    static constexpr int64_t kMaxCubes = int64_t(1) << 22;

private:
    std::vector<uint32_t> mValue;
    std::vector<uint8_t> mKind;
    int32_t mOrigin[3] = {0, 0, 0};
    int32_t mDims[3] = {0, 0, 0};
};

/// Where in a skip-grid cube the octree's voxels are: the bricks of the
/// cube's level-3 node, found through the cube table.  Only for a grid whose
/// cubes are the table's (covers()).
class OctreeBrickRefinement final : public CubeRefinement {
public:
    explicit OctreeBrickRefinement(const OctreeView& view) : mView(view) {}
    /// Whether the view's cube table and bricks cover exactly the grid's cubes.
    static bool covers(const SkipGridView& grid, const OctreeView& view);
    Answer refine(int64_t index, uint64_t words[8]) const override;

private:
    OctreeView mView;
};

/// The octree's acceleration: occupancy read from its nodes (one visit per
/// node down to the cube level), and at full detail the bricks, the cube
/// table and the brick refinement of the start-depth map.
template <>
struct ViewAcceleration<OctreeView> {
    struct ContentData {
        OctreeBricks bricks;
        OctreeCubeTable cubes;
        uint64_t bytes() const { return bricks.bytes() + cubes.bytes(); }
    };
    static SkipGrid buildSkipGrid(const OctreeView& view, bool distances);
    /// At full detail: the bricks and the cube table.
    static ContentData build(const OctreeView& view);
    static void attach(OctreeView& view, const ContentData& data);
    /// The brick refinement where the view has its brick grid on the grid's cubes.
    static std::unique_ptr<CubeRefinement> refinement(const OctreeView& view, const SkipGridView& grid);
    static uint64_t contentStamp(const OctreeView& view) { return view.contentStamp; }
    static int32_t lodLevel(const OctreeView& view) { return view.lodLevel; }
};

} // namespace vdbvox
