// render/accel/brick_normals.h — for each brick of a view's brick grid, the
// stored-normal brick (views/normal_view.h) over the same 8^3 voxels, and
// where the voxels carry contours, the brick's band (views/brick_band.h).
//
// Runs on: host.  Built before the first ray of a first-hit frame with
// stored normals, from the grid's cube table (the grids of
// views/brick_march.h with kinds() and values(): the octree's, the DAG's,
// NanoVDB's), and kept in the AccelerationCache under the content's and the
// normals' stamps (FrameAcceleration::brickNormals): 0.6-0.9 ms on 2 threads
// for the bunny at 512^3, once per content and normals.  The SIMD lanes
// (render/src/packet_march.h) stand on a brick id when they meet an occupied
// voxel; with this table its normal entry is one load away instead of a
// brick key, a hash and a probe through NormalView (the scalar walk's
// cursor).  Same entries either way — the table holds what NormalView::brick
// finds at the brick's corner — so the pixels do not change: measured ~5%
// off a bunny frame with stored normals (512^3, 1080p, 2 threads).
//
// Only for grids whose cubes lie on the normal bricks (an origin on a
// multiple of 8 per axis, as the volumes we build have): elsewhere a cube
// straddles eight normal bricks, and the table stays empty (the lanes ask
// NormalView).  4 bytes per brick id; building it reads the cube table once
// (262,144 cubes on the 512^3 bunny) and the normals' slots once.
//
// The bands (20 bytes per brick id: the normal brick's own band, computed
// when the normals were built, widened by the cubes of the grid's voxels
// without a normal) need the grid's occupancy as bit masks (brickWords():
// the octree's and the DAG's grids) and contours; elsewhere they stay empty
// and walks take every voxel in turn.  Both the single-ray walk
// (marchBrickGrid) and the lanes read them, primary and shadow rays alike.
#pragma once

#include "vdbvox/views/brick_band.h"
#include "vdbvox/views/brick_march.h"
#include "vdbvox/views/normal_view.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

namespace vdbvox {

/// The kernels' side: per brick id, its normal brick's index in the
/// NormalView's brick array, or kNone; and its band, where there are bands.
struct BrickNormalsView {
    static constexpr uint32_t kNone = ~uint32_t(0);
    const uint32_t* normalBrickOf = nullptr;
    const BrickBand* bands = nullptr;

    bool enabled() const { return normalBrickOf != nullptr; }
};

/// The band of a grid brick whose occupancy is `occupied` (8 words, word z
/// holding bit x + 8y), over normal brick `brick` whose own band is `own`
/// (NormalView::bandAt): `own` widened by the cubes of the grid's voxels that
/// have no normal; disabled where it is wider than
/// BrickNormals::kMaxBandWidth (brick_normals.cpp).
BrickBand gridBrickBand(const BrickBand& own, const NormalBrick& brick, const uint64_t occupied[8]);

/// Whether a view walks a brick grid (walksBricks(), brickGrid()).
template <class View, class = void>
struct HasBrickGrid : std::false_type {};
template <class View>
struct HasBrickGrid<View, std::void_t<decltype(std::declval<const View&>().walksBricks())>> : std::true_type {};

/// Whether a brick grid's occupancy is a bit mask (brickWords(): 8 words,
/// word z holding bit x + 8y).
template <class Grid, class = void>
struct GridHasBrickWords : std::false_type {};
template <class Grid>
struct GridHasBrickWords<Grid, std::void_t<decltype(std::declval<const Grid&>().brickWords(0u))>> : std::true_type {};

class BrickNormals {
public:
    /// Bands wider than this (voxels) are dropped: a ray across the brick
    /// would skip little of it, for the cost of the test.
    static constexpr double kMaxBandWidth = 6.0;

    BrickNormals() = default;

    /// The table of `grid`'s bricks over `normals`; empty when there are no
    /// normals or the grid's cubes do not lie on the normal bricks.
    /// `withBands`: the bricks' bands too, where the normals have contours
    /// and the grid's occupancy is a bit mask (frames without acceleration
    /// walk every voxel).
    template <class Grid>
    static BrickNormals build(const Grid& grid, const NormalView& normals, bool withBands = true)
    {
        BrickNormals table;
        if (!normals.enabled()) return table;
        for (int a = 0; a < 3; ++a)
            if ((grid.origin[a] & ((1 << kNormalBrickLog2) - 1)) != 0) return table;
        static_assert(kNormalBrickLog2 == kBrickLog2, "normal bricks and grid cubes are both 8^3");
        const int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
        const uint8_t* kinds = grid.kinds();
        const uint32_t* values = grid.values();
        // Every pass in parallel: built before the frame's first ray, and
        // the first frame of a process pays for it.
        const uint32_t ids = tbb::parallel_reduce(
            tbb::blocked_range<int64_t>(0, nx * ny * nz, 16384), 0u,
            [&](const tbb::blocked_range<int64_t>& r, uint32_t most) {
                for (int64_t c = r.begin(); c != r.end(); ++c)
                    if (kinds[c] == kBrickCube) most = std::max(most, values[c] + 1u);
                return most;
            },
            [](uint32_t a, uint32_t b) { return std::max(a, b); });
        table.mNormalBrickOf.assign(ids, BrickNormalsView::kNone);
        // Bands where the grid's occupancy is a bit mask (for its voxels without a normal).
        constexpr bool kWords = GridHasBrickWords<Grid>::value;
        if (kWords && withBands && normals.bandsOffset != 0) table.mBands.assign(ids, BrickBand::none());
        // From the normal bricks' side: one pass over the table's slots, and
        // per normal brick one read of the cube it lies in.  (A probe per grid
        // brick instead cost 1.4 ms on the bunny, the cache misses of hashing.)
        // Each grid brick holds one normal brick at most: the slots write
        // apart.
        tbb::parallel_for(tbb::blocked_range<uint64_t>(0, normals.slots, 4096),
                          [&](const tbb::blocked_range<uint64_t>& r) {
                              for (uint64_t s = r.begin(); s != r.end(); ++s) {
                                  const uint64_t key = normals.slotKey(s);
                                  if (key == kEmptyNormalKey) continue;
                                  const Coord corner = brickCornerOfKey(key);
                                  const int64_t x = (corner.x - grid.origin[0]) >> kBrickLog2;
                                  const int64_t y = (corner.y - grid.origin[1]) >> kBrickLog2;
                                  const int64_t z = (corner.z - grid.origin[2]) >> kBrickLog2;
                                  if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
                                  const int64_t cube = (z * ny + y) * nx + x;
                                  if (kinds[cube] != kBrickCube) continue;
                                  table.mNormalBrickOf[values[cube]] = normals.slotBrick(s);
                              }
                          });
        // The bands in a second pass, in grid brick order: the occupancy words
        // read and the bands written lie in turn.  (Widened in the slots'
        // order, each brick's three reads missed the cache: 1.0-1.2 ms on the
        // bunny on 2 threads; the whole table now takes 0.6-0.9 ms.
        // Prefetching the normal brick and band eight ids ahead took ~0.1 ms
        // more off: not worth its lines.)
        if constexpr (kWords) {
            if (!table.mBands.empty())
                tbb::parallel_for(
                    tbb::blocked_range<uint32_t>(0, ids, 1024), [&](const tbb::blocked_range<uint32_t>& r) {
                        for (uint32_t id = r.begin(); id != r.end(); ++id) {
                            const uint32_t nb = table.mNormalBrickOf[id];
                            if (nb == BrickNormalsView::kNone) continue;
                            table.mBands[id] =
                                gridBrickBand(*normals.bandAt(nb), *normals.brickAt(nb), grid.brickWords(id));
                        }
                    });
        }
        return table;
    }

    bool enabled() const { return !mNormalBrickOf.empty(); }
    /// Valid while this object lives and is not moved.
    BrickNormalsView view() const
    {
        BrickNormalsView v;
        if (enabled()) v.normalBrickOf = mNormalBrickOf.data();
        if (!mBands.empty()) v.bands = mBands.data();
        return v;
    }
    /// How many bricks have a band.
    uint64_t bandCount() const
    {
        return uint64_t(std::count_if(mBands.begin(), mBands.end(), [](const BrickBand& b) { return b.enabled(); }));
    }
    size_t bytes() const { return mNormalBrickOf.size() * sizeof(uint32_t) + mBands.size() * sizeof(BrickBand); }

private:
    std::vector<uint32_t> mNormalBrickOf;
    std::vector<BrickBand> mBands;
};

} // namespace vdbvox
