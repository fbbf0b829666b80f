// views/nanovdb_view.h — the OpenVDB backend's render view: a NanoVDB grid.
//
// Runs on: host and device.  The grid is NanoVDB's own pointer-free buffer
// (made from the OpenVDB tree by OpenToNanoVDB), holding the packed RGBA8
// voxels as int32 — the same encoding as the OpenVDB grid.  The view keeps one
// pointer to the grid (host or device copy) and the tight active bounds.
//
// Traversal is hierarchical DDA over NanoVDB's nodes: the read accessor's
// getDim() names the size of the empty node or tile containing a voxel (4096,
// 128, 8) or 1 inside a leaf, and marchCells() skips that whole node in one
// step — the empty-space skipping of NanoVDB's HDDA, stepped with the
// project's shared crossing arithmetic so the images match the other views.
//
// With a derived cube table (render/accel/nanovdb_acceleration.h: one
// entry per 8^3 cube of the active bounds, a leaf or the value of the tile
// around it), first-hit and shadow walks take the two-level brick DDA of
// brick_march.h over NanoVDB's own 8^3 leaves instead — no accessor query
// per step — with the same voxels and crossings as every other view.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/views/brick_march.h"
#include "vdbvox/views/cell_march.h"
#include "vdbvox/base/voxel.h"

#include <nanovdb/NanoVDB.h>

#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// The derived table of a NanoVDB grid's 8^3 cubes (host memory; see the
/// header comment): kind kBrickCube with the leaf's index from the first
/// leaf, or 3 (an 8^3 cell) with the value of the tile or background there.
struct NanoVdbCubeTableView {
    const uint32_t* value = nullptr; ///< per cube, dims[0] fastest
    const uint8_t* kind = nullptr;
    int32_t origin[3] = {0, 0, 0}; ///< voxel at the corner of cube (0,0,0), a multiple of 8
    int32_t dims[3] = {0, 0, 0};

    VDBVOX_HOSTDEV bool enabled() const { return kind != nullptr; }
};
static_assert(std::is_trivially_copyable_v<NanoVdbCubeTableView>);

struct NanoVdbView {
    using Grid = nanovdb::NanoGrid<int32_t>;
    using Leaf = nanovdb::NanoLeaf<int32_t>;

    const Grid* grid = nullptr;
    uint64_t gridBytes = 0; ///< size of the grid buffer (for uploads)
    CoordBBox activeBounds;
    /// Optional derived cube table (host only): first-span walks take the
    /// brick DDA over the leaves.
    NanoVdbCubeTableView cubes;
    /// Host: the volume's stamp for this grid's content (base/content_stamp.h);
    /// 0 for a view over a caller's grid.  Derived data is cached under it.
    uint64_t contentStamp = 0;

    /// The one buffer the view reads: NanoVDB's pointer-free grid.
    VDBVOX_HOSTDEV const void* buffer() const { return grid; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return gridBytes; }
    /// The same view over a copy of buffer() elsewhere (device memory).
    VDBVOX_HOSTDEV NanoVdbView withBuffer(const void* p) const
    {
        NanoVdbView v = *this;
        v.grid = static_cast<const Grid*>(p);
        v.cubes = NanoVdbCubeTableView(); // host memory: not for a copy elsewhere
        return v;
    }

    VDBVOX_HOSTDEV CoordBBox bounds() const { return activeBounds; }

    VDBVOX_HOSTDEV Rgba8 value(const Coord& c) const
    {
        if (!grid || activeBounds.empty()) return Rgba8();
        const int32_t v = grid->tree().getValue(nanovdb::Coord(c.x, c.y, c.z));
        return Rgba8(uint32_t(v)).normalized();
    }

    struct Walker {
        using Leaf = nanovdb::NanoLeaf<int32_t>;
        typename Grid::AccessorType acc;
        int32_t gridOrigin[3] = {0, 0, 0}; ///< NanoVDB nodes align to absolute multiples of their size
        // Leaves are 8^3 bricks with their values in one array: walks for
        // first-span visitors (span.h) stop at a leaf and marchCells() crosses
        // it voxel by voxel, reading the array, not one accessor query each.
        static constexpr bool kBricks = true;
        bool useBricks;
        bool brick = false;
        const Leaf* leaf = nullptr;
        VDBVOX_HOSTDEV explicit Walker(const Grid& g, bool bricks = false) : acc(g.getAccessor()), useBricks(bricks) {}
        VDBVOX_HOSTDEV uint32_t cellAt(const int32_t p[3], int& log2Size)
        {
            const nanovdb::Coord ijk(p[0], p[1], p[2]);
            const int dummyRay = 0; // getDim ignores the ray
            const uint32_t dim = acc.getDim(ijk, dummyRay);
            brick = false;
            if (useBricks && dim == 1u) {
                leaf = acc.probeLeaf(ijk);
                if (leaf) {
                    brick = true;
                    log2Size = 3;
                    return 0u;
                }
            }
            int l = 0;
            while ((uint32_t(1) << l) < dim) ++l;
            log2Size = l;
            return uint32_t(acc.getValue(ijk));
        }
        /// Voxel `rel` (0..7 per axis) of the leaf the last cellAt() stopped
        /// at (NanoVDB's leaf order: x slowest, z fastest).
        VDBVOX_HOSTDEV uint32_t brickVoxel(const int32_t rel[3]) const
        {
            return uint32_t(leaf->getValue(uint32_t((rel[0] << 6) | (rel[1] << 3) | rel[2])));
        }
    };

    /// The cube table and the leaves as the grid of marchBrickGrid()
    /// (brick_march.h): a leaf is a brick, its id the leaf's index.
    struct BrickGrid {
        const Leaf* leaves;
        const NanoVdbCubeTableView& table;
        int32_t origin[3];
        int32_t dims[3];
        int32_t cellOrigin[3] = {0, 0, 0}; ///< NanoVDB's nodes align to absolute multiples of their size
        VDBVOX_HOSTDEV explicit BrickGrid(const NanoVdbView& v) : leaves(v.grid->tree().getFirstLeaf()), table(v.cubes)
        {
            for (int a = 0; a < 3; ++a) {
                origin[a] = v.cubes.origin[a];
                dims[a] = v.cubes.dims[a];
            }
        }
        VDBVOX_HOSTDEV uint8_t kind(int64_t cube) const { return table.kind[cube]; }
        VDBVOX_HOSTDEV uint32_t value(int64_t cube) const { return table.value[cube]; }
        // The arrays behind kind() and value(), for walks that load several at once.
        VDBVOX_HOSTDEV const uint8_t* kinds() const { return table.kind; }
        VDBVOX_HOSTDEV const uint32_t* values() const { return table.value; }
        /// NanoVDB's leaf order: x slowest, z fastest.
        VDBVOX_HOSTDEV uint32_t colour(uint32_t leaf, const int32_t rel[3]) const
        {
            return uint32_t(leaves[leaf].getValue(uint32_t((rel[0] << 6) | (rel[1] << 3) | rel[2])));
        }
        VDBVOX_HOSTDEV bool occupied(uint32_t leaf, const int32_t rel[3]) const { return colour(leaf, rel) != 0u; }
    };

    /// The brick walk of first-span marches (the leaves as bricks, once a
    /// cube table is attached), as OctreeView's.
    VDBVOX_HOSTDEV bool walksBricks() const { return grid && !activeBounds.empty() && cubes.enabled(); }
    VDBVOX_HOSTDEV BrickGrid brickGrid() const { return BrickGrid(*this); }
    VDBVOX_HOSTDEV const CoordBBox& marchBounds() const { return activeBounds; }
    /// Every step moves at least one voxel: 3 x the longest edge bounds any ray.
    VDBVOX_HOSTDEV uint32_t maxMarchSteps() const
    {
        int64_t longest = activeBounds.dim(0);
        if (activeBounds.dim(1) > longest) longest = activeBounds.dim(1);
        if (activeBounds.dim(2) > longest) longest = activeBounds.dim(2);
        return uint32_t(3 * longest + 8);
    }

    template <class Visitor>
    VDBVOX_HOSTDEV uint32_t march(const Ray& ray, Visitor& visit) const
    {
        if (!grid || activeBounds.empty()) return 0;
        if constexpr (StopsAtFirstSpan<Visitor>::value) {
            if (walksBricks()) return marchBrickGrid(ray, activeBounds, brickGrid(), visit, maxMarchSteps());
        }
        Walker walker(*grid, StopsAtFirstSpan<Visitor>::value);
        return marchCells(ray, activeBounds, walker, visit, maxMarchSteps());
    }
};
static_assert(std::is_trivially_copyable_v<NanoVdbView>);

} // namespace vdbvox
