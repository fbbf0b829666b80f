// render/accel/nanovdb_acceleration.cpp — the NanoVDB view's skip-grid
// occupancy (host).
#include "vdbvox/render/accel/nanovdb_acceleration.h"
#include "vdbvox/render/accel/walker_occupancy.h"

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

} // namespace vdbvox
