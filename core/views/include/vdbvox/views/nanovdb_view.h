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
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/views/cell_march.h"
#include "vdbvox/base/voxel.h"

#include <nanovdb/NanoVDB.h>

#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct NanoVdbView {
    using Grid = nanovdb::NanoGrid<int32_t>;

    const Grid* grid = nullptr;
    uint64_t gridBytes = 0; ///< size of the grid buffer (for uploads)
    CoordBBox activeBounds;

    /// The one buffer the view reads: NanoVDB's pointer-free grid.
    VDBVOX_HOSTDEV const void* buffer() const { return grid; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return gridBytes; }
    /// The same view over a copy of buffer() elsewhere (device memory).
    VDBVOX_HOSTDEV NanoVdbView withBuffer(const void* p) const
    {
        NanoVdbView v = *this;
        v.grid = static_cast<const Grid*>(p);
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

    template <class Visitor>
    VDBVOX_HOSTDEV uint32_t march(const Ray& ray, Visitor& visit) const
    {
        if (!grid || activeBounds.empty()) return 0;
        Walker walker(*grid, StopsAtFirstSpan<Visitor>::value);
        int64_t longest = activeBounds.dim(0);
        if (activeBounds.dim(1) > longest) longest = activeBounds.dim(1);
        if (activeBounds.dim(2) > longest) longest = activeBounds.dim(2);
        return marchCells(ray, activeBounds, walker, visit, uint32_t(3 * longest + 8));
    }
};
static_assert(std::is_trivially_copyable_v<NanoVdbView>);

} // namespace vdbvox
