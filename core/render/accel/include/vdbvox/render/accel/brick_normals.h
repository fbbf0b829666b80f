// render/accel/brick_normals.h — for each brick of a view's brick grid, the
// stored-normal brick (views/normal_view.h) over the same 8^3 voxels.
//
// Runs on: host.  Built per first-hit frame with stored normals, before the
// first ray, from the grid's cube table (the grids of views/brick_march.h
// with kinds() and values(): the octree's, the DAG's, NanoVDB's).  The SIMD
// lanes (render/src/packet_march.h) stand on a brick id when they meet an
// occupied voxel; with this table its normal entry is one load away instead
// of a brick key, a hash and a probe through NormalView (the scalar walk's
// cursor).  Same entries either way — the table holds what NormalView::brick
// finds at the brick's corner — so the pixels do not change: measured ~5% off
// a bunny frame with stored normals (512^3, 1080p, 2 threads), the table's
// build (0.33 ms) included.
//
// Only for grids whose cubes lie on the normal bricks (an origin on a
// multiple of 8 per axis, as the volumes we build have): elsewhere a cube
// straddles eight normal bricks, and the table stays empty (the lanes ask
// NormalView).  4 bytes per brick id; building it reads the cube table once
// (262,144 cubes on the 512^3 bunny) and the normals' slots once.
#pragma once

#include "vdbvox/views/brick_march.h"
#include "vdbvox/views/normal_view.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vdbvox {

/// The kernels' side: per brick id, its normal brick's index in the
/// NormalView's brick array, or kNone.
struct BrickNormalsView {
    static constexpr uint32_t kNone = ~uint32_t(0);
    const uint32_t* normalBrickOf = nullptr;

    bool enabled() const { return normalBrickOf != nullptr; }
};

class BrickNormals {
public:
    BrickNormals() = default;

    /// The table of `grid`'s bricks over `normals`; empty when there are no
    /// normals or the grid's cubes do not lie on the normal bricks.
    template <class Grid>
    static BrickNormals build(const Grid& grid, const NormalView& normals)
    {
        BrickNormals table;
        if (!normals.enabled()) return table;
        for (int a = 0; a < 3; ++a)
            if ((grid.origin[a] & ((1 << kNormalBrickLog2) - 1)) != 0) return table;
        static_assert(kNormalBrickLog2 == kBrickLog2, "normal bricks and grid cubes are both 8^3");
        const int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
        const uint8_t* kinds = grid.kinds();
        const uint32_t* values = grid.values();
        uint32_t ids = 0;
        for (int64_t c = 0; c < nx * ny * nz; ++c)
            if (kinds[c] == kBrickCube) ids = std::max(ids, values[c] + 1u);
        table.mNormalBrickOf.assign(ids, BrickNormalsView::kNone);
        // From the normal bricks' side: one pass over the table's slots, and
        // per normal brick one read of the cube it lies in.  (A probe per grid
        // brick instead cost 1.4 ms on the bunny, the cache misses of hashing.)
        for (uint64_t s = 0; s < normals.slots; ++s) {
            const uint64_t key = normals.slotKey(s);
            if (key == kEmptyNormalKey) continue;
            const Coord corner = brickCornerOfKey(key);
            const int64_t x = (corner.x - grid.origin[0]) >> kBrickLog2;
            const int64_t y = (corner.y - grid.origin[1]) >> kBrickLog2;
            const int64_t z = (corner.z - grid.origin[2]) >> kBrickLog2;
            if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
            const int64_t cube = (z * ny + y) * nx + x;
            if (kinds[cube] == kBrickCube) table.mNormalBrickOf[values[cube]] = normals.slotBrick(s);
        }
        return table;
    }

    bool enabled() const { return !mNormalBrickOf.empty(); }
    /// Valid while this object lives and is not moved.
    BrickNormalsView view() const
    {
        BrickNormalsView v;
        if (enabled()) v.normalBrickOf = mNormalBrickOf.data();
        return v;
    }
    size_t bytes() const { return mNormalBrickOf.size() * sizeof(uint32_t); }

private:
    std::vector<uint32_t> mNormalBrickOf;
};

} // namespace vdbvox
