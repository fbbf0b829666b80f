// vdb_import.cpp — foreign .vdb grids (fog volumes, level sets) into our
// packed-RGBA8 Int32 grid (host).
#include "vdb_impl.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/octahedral.h"

#include <openvdb/tools/LevelSetUtil.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace vdbvox {

namespace {

/// A fog volume's densities as alpha: density x scale in 8 bits, never
/// rounded to nothing (a voxel with any density keeps at least 1/255).
struct FogImport {
    double scale = 1.0;
    double largest = 0.0;
    uint64_t nonPositive = 0; ///< active voxels with density <= 0: no fog there, left out
};

uint32_t alphaByte(double density, double scale)
{
    const double a = std::clamp(density * scale, 0.0, 1.0);
    return uint32_t(std::clamp<long>(std::lround(a * 255.0), 1, 255));
}

/// The colour at a fog voxel: its Cd (linear RGB 0..1) where the file has one.
template <class ColourAcc>
uint32_t rgbAt(ColourAcc* cd, const openvdb::Coord& ijk, Rgba8 fallback)
{
    if (!cd) return fallback.packed() & 0xffffff00u;
    const openvdb::Vec3s c = cd->getValue(ijk);
    auto byte = [](float v) { return uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
    return (byte(c.x()) << 24) | (byte(c.y()) << 16) | (byte(c.z()) << 8);
}

template <class GridT>
openvdb::Int32Grid::Ptr fromFog(const GridT& fog, const VdbImportOptions& options, const openvdb::Vec3SGrid* cd,
                                FogImport& stats)
{
    for (auto it = fog.cbeginValueOn(); it; ++it) stats.largest = std::max(stats.largest, double(*it));
    stats.scale = options.densityScale > 0.0 ? options.densityScale : (stats.largest > 1.0 ? 1.0 / stats.largest : 1.0);
    auto out = openvdb::Int32Grid::create(0);
    auto acc = out->getAccessor();
    auto cdAcc = cd ? std::optional<openvdb::Vec3SGrid::ConstAccessor>(cd->getConstAccessor()) : std::nullopt;
    for (auto it = fog.cbeginValueOn(); it; ++it) {
        if (!(double(*it) > 0.0)) {
            stats.nonPositive += it.isVoxelValue() ? 1 : it.getVoxelCount();
            continue;
        }
        const uint32_t a = alphaByte(double(*it), stats.scale);
        if (it.isVoxelValue()) {
            acc.setValueOn(it.getCoord(), int32_t(rgbAt(cdAcc ? &*cdAcc : nullptr, it.getCoord(), options.colour) | a));
        } else {
            // An active tile: one value, coloured as at its first voxel.
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            out->tree().fill(box, int32_t(rgbAt(cdAcc ? &*cdAcc : nullptr, box.min(), options.colour) | a), true);
        }
    }
    return out;
}

/// The SDF's gradient at a voxel, by central differences in index space
/// (one-sided where a neighbour is outside the narrow band, whose inactive
/// background value is no distance).  A level set's transform is a uniform
/// scale, so the index-space direction is the world's.
template <class Accessor>
openvdb::Vec3d sdfGradient(Accessor& acc, const openvdb::Coord& ijk, double centre)
{
    openvdb::Vec3d g(0.0);
    for (int a = 0; a < 3; ++a) {
        openvdb::Coord lo = ijk, hi = ijk;
        lo[a] -= 1;
        hi[a] += 1;
        typename Accessor::ValueType vlo, vhi;
        const bool haveLo = acc.probeValue(lo, vlo), haveHi = acc.probeValue(hi, vhi);
        if (haveLo && haveHi) g[a] = (double(vhi) - double(vlo)) * 0.5;
        else if (haveHi) g[a] = double(vhi) - centre;
        else if (haveLo) g[a] = centre - double(vlo);
    }
    return g;
}

template <class GridT>
openvdb::Int32Grid::Ptr fromLevelSet(const GridT& sdf, const VdbImportOptions& options,
                                     std::vector<NormalRecord>* normals)
{
    auto out = openvdb::Int32Grid::create(0);
    const int32_t value = int32_t(options.colour.packed());
    // Surface: voxels whose centre lies within one voxel of the zero crossing.
    // With exact distances half a diagonal (0.87 voxels) would catch every
    // voxel the surface passes through, but level sets made from meshes are
    // approximate near the surface and that thin a band leaves pinholes rays
    // slip through.
    const double band = sdf.voxelSize().x();
    auto sdfAcc = sdf.getConstAccessor();
    // Normals only where a ray can see the surface: band voxels (with the
    // interior, those inside), never the interior's depths.
    auto keepNormal = [&](const openvdb::Coord& ijk, double d) {
        if (!normals) return;
        const openvdb::Vec3d g = sdfGradient(sdfAcc, ijk, d);
        const double len = g.length();
        if (len > 0.0 && std::isfinite(len))
            normals->push_back({Coord(ijk.x(), ijk.y(), ijk.z()),
                                encodeOctahedral(Vec3(float(g.x() / len), float(g.y() / len), float(g.z() / len)))});
    };
    if (options.levelSetInterior) {
        // Inside = negative distance, including the interior tiles outside the band.
        openvdb::BoolGrid::Ptr mask = openvdb::tools::sdfInteriorMask(sdf);
        out->setTree(openvdb::Int32Tree::Ptr(new openvdb::Int32Tree(mask->tree(), 0, value, openvdb::TopologyCopy())));
        if (normals)
            for (auto it = sdf.cbeginValueOn(); it; ++it)
                if (it.isVoxelValue() && std::abs(double(*it)) <= band && out->tree().isValueOn(it.getCoord()))
                    keepNormal(it.getCoord(), double(*it));
        return out;
    }
    auto acc = out->getAccessor();
    for (auto it = sdf.cbeginValueOn(); it; ++it)
        if (it.isVoxelValue() && std::abs(double(*it)) <= band) {
            acc.setValueOn(it.getCoord(), value);
            keepNormal(it.getCoord(), double(*it));
        }
    return out;
}

} // namespace

openvdb::Int32Grid::Ptr importForeignGrid(const openvdb::GridBase::Ptr& grid, const VdbImportOptions& options,
                                          const std::string& where, std::string& note,
                                          const openvdb::Vec3SGrid* colours, std::vector<NormalRecord>* normals)
{
    const std::string type = grid->valueType();
    if (type == "ptdataidx32" || type == "ptdataidx64")
        throw Error(where + " holds point data (OpenVDB points), not voxels; vdbvox does not voxelize points");
    const bool levelSet = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
    VDBVOX_CHECK(levelSet || !options.levelSetNormals, where,
                 " is a fog volume (density), not a level set: it has no surface to take normals from "
                 "(stored normals come from a level set's distances or a mesh's triangles)");
    std::vector<NormalRecord>* keep = options.levelSetNormals ? normals : nullptr;
    openvdb::Int32Grid::Ptr out;
    FogImport fog;
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid)) {
        out = levelSet ? fromLevelSet(*f, options, keep) : fromFog(*f, options, colours, fog);
    } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(grid)) {
        out = levelSet ? fromLevelSet(*d, options, keep) : fromFog(*d, options, colours, fog);
    } else if (grid->isType<openvdb::Int32Grid>()) {
        throw Error(where + " is an int32 grid without vdbvox's colour encoding; vdbvox reads float fog volumes and "
                            "level sets, and its own colour grids");
    } else {
        throw Error(where + " has values of type '" + type +
                    "'; vdbvox reads float/double fog volumes and level sets, and its own colour grids");
    }
    if (levelSet) {
        note = options.levelSetInterior ? "level set: interior voxels" : "level set: voxels on the zero crossing";
        if (keep) note += detail::concat("; ", keep->size(), " stored normals from the SDF gradient");
    } else {
        note = detail::concat("fog volume: alpha = density x ", fog.scale,
                              options.densityScale > 0.0 ? " (--density-scale)"
                              : fog.scale < 1.0          ? " (1 / the largest density, so none saturates)"
                                                         : "",
                              "; densities up to ", fog.largest, colours ? "; colour from the Cd grid" : "");
        if (fog.nonPositive > 0)
            note += detail::concat("; ", fog.nonPositive, " active voxels with density <= 0 left out (no fog there)");
    }
    VDBVOX_CHECK(out->activeVoxelCount() > 0, where, " yields no voxels (",
                 levelSet ? "the level set has no surface voxels" : "every density is zero", ")");
    return out;
}

} // namespace vdbvox
