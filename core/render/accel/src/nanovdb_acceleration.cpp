// render/accel/nanovdb_acceleration.cpp — the NanoVDB view's skip-grid
// occupancy and cube table (host).
#include "vdbvox/render/accel/nanovdb_acceleration.h"
#include "vdbvox/render/accel/walker_occupancy.h"

#include "brick_util.h"

#include <cmath>
#include <utility>

namespace vdbvox {

SkipGrid ViewAcceleration<NanoVdbView>::buildSkipGrid(const NanoVdbView& view, bool distances)
{
    if (!view.grid) return SkipGrid();
    const NanoVdbView::Walker probe(*view.grid);
    return SkipGrid::build(view.bounds(), probe.gridOrigin, 0, distances,
                           [&view](const CubeGridLayout& layout, std::vector<uint8_t>& occupancy) {
                               markOccupiedByWalker<NanoVdbView::Walker>(view.bounds(), layout, occupancy, [&view] {
                                   return NanoVdbView::Walker(*view.grid);
                               });
                           });
}

ViewAcceleration<NanoVdbView>::ContentData ViewAcceleration<NanoVdbView>::build(const NanoVdbView& view)
{
    ContentData data;
    if (!view.grid || view.activeBounds.empty()) return data;
    int32_t* origin = data.origin;
    int32_t* dims = data.dims;
    int64_t cubes = 1;
    // The skip grid's layout (skip_grid.cpp): cubes on NanoVDB's absolute
    // 8^3 leaf grid over the bounds and one empty cube around them, so the
    // start-depth map can ask the table about the grid's own cubes.
    for (int a = 0; a < 3; ++a) {
        const int32_t first = (view.activeBounds.min[a] >> kBrickLog2) - 1;
        const int32_t last = (view.activeBounds.max[a] >> kBrickLog2) + 1;
        origin[a] = first * (int32_t(1) << kBrickLog2);
        dims[a] = last - first + 1;
        cubes *= dims[a];
    }
    if (cubes > kMaxCubes) return ContentData();
    data.kind.assign(size_t(cubes), uint8_t(kBrickLog2));
    data.value.assign(size_t(cubes), 0u);
    const auto& tree = view.grid->tree();
    const NanoVdbView::Leaf* first = tree.getFirstLeaf();
    auto acc = view.grid->getAccessor();
    for (int32_t z = 0; z < dims[2]; ++z)
        for (int32_t y = 0; y < dims[1]; ++y)
            for (int32_t x = 0; x < dims[0]; ++x) {
                const nanovdb::Coord corner(origin[0] + x * 8, origin[1] + y * 8, origin[2] + z * 8);
                const size_t i = (size_t(z) * size_t(dims[1]) + size_t(y)) * size_t(dims[0]) + size_t(x);
                if (const NanoVdbView::Leaf* leaf = acc.probeLeaf(corner)) {
                    data.kind[i] = kBrickCube;
                    data.value[i] = uint32_t(leaf - first);
                } else {
                    data.value[i] = uint32_t(acc.getValue(corner)); // the tile's (or the background)
                }
            }
    return data;
}

void ViewAcceleration<NanoVdbView>::attach(NanoVdbView& view, const ContentData& data)
{
    NanoVdbCubeTableView& t = view.cubes;
    t = NanoVdbCubeTableView();
    if (data.kind.empty()) return;
    t.kind = data.kind.data();
    t.value = data.value.data();
    for (int a = 0; a < 3; ++a) {
        t.origin[a] = data.origin[a];
        t.dims[a] = data.dims[a];
    }
}

bool NanoVdbLeafRefinement::covers(const SkipGridView& grid, const NanoVdbView& view)
{
    const NanoVdbCubeTableView& t = view.cubes;
    return t.enabled() && cubeTableOnSkipGrid(grid, t.origin, t.dims);
}

CubeRefinement::Answer NanoVdbLeafRefinement::refine(int64_t index, uint64_t words[8]) const
{
    const NanoVdbCubeTableView& t = mView.cubes;
    if (t.kind[index] != kBrickCube) return t.value[index] == 0u ? Answer::Empty : Answer::WholeCube;
    // NanoVDB's mask word x holds bit 8y + z; the refinement's word z holds
    // bit x + 8y.  Per row y, the 8x8 bits (x, z) are a bit matrix to
    // transpose: byte x of `m` is row y of word x (bit z), and after
    // transposeBits8x8 byte z holds bit x.
    const auto& mask = mView.grid->tree().getFirstLeaf()[t.value[index]].valueMask();
    uint64_t leaf[8];
    for (int w = 0; w < 8; ++w) leaf[w] = mask.template getWord<uint64_t>(w);
    std::fill_n(words, 8, uint64_t(0));
    for (int y = 0; y < 8; ++y) {
        uint64_t m = 0;
        for (int x = 0; x < 8; ++x) m |= ((leaf[x] >> (8 * y)) & 0xffu) << (8 * x);
        m = transposeBits8x8(m);
        for (int z = 0; z < 8; ++z) words[z] |= ((m >> (8 * z)) & 0xffu) << (8 * y);
    }
    return Answer::Voxels;
}

std::unique_ptr<CubeRefinement> ViewAcceleration<NanoVdbView>::refinement(const NanoVdbView& view,
                                                                          const SkipGridView& grid)
{
    if (!NanoVdbLeafRefinement::covers(grid, view)) return nullptr;
    return std::make_unique<NanoVdbLeafRefinement>(view);
}

} // namespace vdbvox
