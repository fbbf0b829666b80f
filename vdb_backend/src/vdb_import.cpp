// vdb_import.cpp — foreign .vdb grids (fog volumes, level sets) into our
// packed-RGBA8 Int32 grid (host).
#include "vdb_impl.h"

#include "vdbvox/base/error.h"

#include <openvdb/tools/LevelSetUtil.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

namespace {

uint32_t withAlpha(Rgba8 colour, float alpha)
{
    const float a = std::clamp(alpha, 0.0f, 1.0f);
    const auto byte = uint32_t(std::lround(a * 255.0f));
    return (colour.packed() & 0xffffff00u) | byte;
}

template <class GridT>
openvdb::Int32Grid::Ptr fromFog(const GridT& fog, Rgba8 colour)
{
    auto out = openvdb::Int32Grid::create(0);
    auto acc = out->getAccessor();
    for (auto it = fog.cbeginValueOn(); it; ++it) {
        const uint32_t v = withAlpha(colour, float(*it));
        if ((v & 0xffu) == 0) continue; // densities that round to zero are empty
        if (it.isVoxelValue()) acc.setValueOn(it.getCoord(), int32_t(v));
        else {
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            out->tree().fill(box, int32_t(v), true);
        }
    }
    return out;
}

template <class GridT>
openvdb::Int32Grid::Ptr fromLevelSet(const GridT& sdf, const VdbImportOptions& options)
{
    auto out = openvdb::Int32Grid::create(0);
    const int32_t value = int32_t(options.colour.packed());
    if (options.levelSetInterior) {
        // Inside = negative distance, including the interior tiles outside the band.
        openvdb::BoolGrid::Ptr mask = openvdb::tools::sdfInteriorMask(sdf);
        out->setTree(openvdb::Int32Tree::Ptr(new openvdb::Int32Tree(mask->tree(), 0, value, openvdb::TopologyCopy())));
        return out;
    }
    // Surface: voxels whose centre lies within one voxel of the zero crossing.
    // With exact distances half a diagonal (0.87 voxels) would catch every
    // voxel the surface passes through, but level sets made from meshes are
    // approximate near the surface and that thin a band leaves pinholes rays
    // slip through.
    const double band = sdf.voxelSize().x();
    auto acc = out->getAccessor();
    for (auto it = sdf.cbeginValueOn(); it; ++it)
        if (it.isVoxelValue() && std::abs(double(*it)) <= band) acc.setValueOn(it.getCoord(), value);
    return out;
}

} // namespace

openvdb::Int32Grid::Ptr importForeignGrid(const openvdb::GridBase::Ptr& grid, const VdbImportOptions& options,
                                          const std::string& where, std::string& note)
{
    const std::string type = grid->valueType();
    if (type == "ptdataidx32" || type == "ptdataidx64")
        throw Error(where + " holds point data (OpenVDB points), not voxels; vdbvox does not voxelize points — "
                            "pick a voxel grid with --grid");
    const bool levelSet = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
    openvdb::Int32Grid::Ptr out;
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid)) {
        out = levelSet ? fromLevelSet(*f, options) : fromFog(*f, options.colour);
    } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(grid)) {
        out = levelSet ? fromLevelSet(*d, options) : fromFog(*d, options.colour);
    } else if (grid->isType<openvdb::Int32Grid>()) {
        throw Error(where + " is an int32 grid without vdbvox's colour encoding; vdbvox reads float fog volumes and "
                            "level sets, and its own colour grids");
    } else {
        throw Error(where + " has values of type '" + type +
                    "'; vdbvox reads float/double fog volumes and level sets, and its own colour grids");
    }
    if (levelSet)
        note = options.levelSetInterior ? "level set: interior voxels" : "level set: voxels on the zero crossing";
    else note = "fog volume: alpha = density";
    VDBVOX_CHECK(out->activeVoxelCount() > 0, where, " yields no voxels (",
                 levelSet ? "the level set has no surface voxels" : "every density is zero", ")");
    return out;
}

} // namespace vdbvox
