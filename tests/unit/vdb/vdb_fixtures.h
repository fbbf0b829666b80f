// vdb_fixtures.h — the volume the OpenVDB backend tests share (test-only, host).
#pragma once

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/vdb/vdb_volume.h"

#include <memory>

namespace vdbvox::test {

/// A translucent torus at 64^3 plus one faint voxel at the corner.
inline std::unique_ptr<VdbVolume> sampleVdbVolume()
{
    auto v = std::make_unique<VdbVolume>(CoordBBox::fromDim(64, 64, 64), Transform(2.0 / 64, DVec3(-1.0)));
    generateInto(*v, *makeShape("torus", {}), Rgba8(230, 140, 60, 200));
    v->setVoxel(Coord(0, 0, 0), Rgba8(1, 2, 3, 51));
    return v;
}

} // namespace vdbvox::test
