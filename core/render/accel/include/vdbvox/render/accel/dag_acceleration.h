// render/accel/dag_acceleration.h — what the DAG view offers the render
// acceleration: its brick grid (cube table, instances and shared occupancy
// bricks), skip-grid occupancy and the brick refinement of the start-depth map.
//
// Runs on: host.  The octree flattens its tree above level 3 into a cube
// table and gives each level-3 node a brick; the DAG does the same, with two
// differences its sharing brings: a brick belongs to a distinct level-3 node
// (many cubes may show one brick), and a cube names an instance — node,
// brick and the rank of its first cell — because a shared node does not know
// its rank.  Built at full detail only, like the octree's.
#pragma once

#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/render/accel/view_acceleration.h"
#include "vdbvox/views/dag_view.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace vdbvox {

class DagBrickGrid {
public:
    DagBrickGrid() = default;
    /// Empty (disabled) for DAGs of depth <= 3, empty ones, a uniform root,
    /// or bounds of more than kMaxCubes cubes.
    static DagBrickGrid build(const DagView& view);
    bool enabled() const { return !mKind.empty(); }
    /// The view's grid; valid while this object lives and is not moved.
    DagBrickGridView view() const;
    size_t bytes() const
    {
        return mKind.size() + mValue.size() * sizeof(uint32_t) + mMasks.size() * sizeof(uint64_t) +
               mInstances.size() * sizeof(DagCubeInstance);
    }
    /// As the octree's cube table (20 MiB of table).
    static constexpr int64_t kMaxCubes = int64_t(1) << 22;

private:
    std::vector<uint32_t> mValue;
    std::vector<uint8_t> mKind;
    std::vector<uint64_t> mMasks;
    std::vector<DagCubeInstance> mInstances;
    int32_t mOrigin[3] = {0, 0, 0};
    int32_t mDims[3] = {0, 0, 0};
};

/// The DAG's upper levels decoded (views/dag_view.h, DagTopNode): a walk
/// restarts at the root for every ray, and reading a node of the bit
/// streams costs several dependent loads where the octree reads one word,
/// so the levels a frame's rays all cross are decoded once per content (kept between frames) —
/// whole levels from the root down while they fit kMaxNodes (48 B each).
class DagTopTable {
public:
    DagTopTable() = default;
    /// Empty for empty DAGs, a uniform root and depths below 4.
    static DagTopTable build(const DagView& view);
    /// The view's table; valid while this object lives and is not moved.
    DagTopView view() const;
    size_t bytes() const { return mNodes.size() * sizeof(DagTopNode); }
    static constexpr uint64_t kMaxNodes = uint64_t(1) << 18;

private:
    std::vector<DagTopNode> mNodes;
    DagTopView mView;
};

/// Where in a skip-grid cube the DAG's voxels are: the brick of the cube's
/// level-3 instance.  Only for a grid whose cubes are the brick grid's.
class DagBrickRefinement final : public CubeRefinement {
public:
    explicit DagBrickRefinement(const DagView& view) : mView(view) {}
    static bool covers(const SkipGridView& grid, const DagView& view);
    Answer refine(int64_t index, uint64_t words[8]) const override;

private:
    DagView mView;
};

template <>
struct ViewAcceleration<DagView> {
    struct ContentData {
        DagBrickGrid grid;
        DagTopTable top;
        uint64_t bytes() const { return grid.bytes() + top.bytes(); }
    };
    static SkipGrid buildSkipGrid(const DagView& view, bool distances);
    /// The decoded top levels, and at full detail the brick grid.
    static ContentData build(const DagView& view);
    static void attach(DagView& view, const ContentData& data);
    static std::unique_ptr<CubeRefinement> refinement(const DagView& view, const SkipGridView& grid);
    static uint64_t contentStamp(const DagView& view) { return view.contentStamp; }
    static int32_t lodLevel(const DagView& view) { return view.lodLevel; }
};

} // namespace vdbvox
