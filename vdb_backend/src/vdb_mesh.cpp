// vdb_mesh.cpp — occupancy isosurface through OpenVDB's volumeToMesh (host).
#include "vdbvox/vdb/vdb_mesh.h"
#include "vdb_impl.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/volume/volume.h"

#include <openvdb/tools/Filter.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

namespace {

/// The colour of the active voxel nearest to index-space point p (searched in
/// growing shells up to 3 voxels; the surface lies within that of a voxel).
Rgba8 nearestColour(const Volume& volume, const DVec3& p)
{
    const Coord centre(int32_t(std::floor(p.x)), int32_t(std::floor(p.y)), int32_t(std::floor(p.z)));
    for (int r = 0; r <= 3; ++r) {
        double best = 1e300;
        Rgba8 colour;
        for (int dx = -r; dx <= r; ++dx)
            for (int dy = -r; dy <= r; ++dy)
                for (int dz = -r; dz <= r; ++dz) {
                    if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue; // the shell only
                    const Coord c = centre + Coord(dx, dy, dz);
                    if (!volume.extent().contains(c)) continue;
                    const Rgba8 v = volume.getVoxel(c);
                    if (v.isEmpty()) continue;
                    const DVec3 d = DVec3(c.x + 0.5, c.y + 0.5, c.z + 0.5) - p;
                    if (glm::dot(d, d) < best) best = glm::dot(d, d), colour = v;
                }
        if (!colour.isEmpty()) return colour;
    }
    return kDefaultMeshColour;
}

} // namespace

Mesh isosurfaceMesh(const Volume& volume, int smoothing, double adaptivity)
{
    VDBVOX_CHECK(smoothing >= 0 && smoothing <= 8, "--smooth width must be 0..8 voxels");
    VDBVOX_CHECK(adaptivity >= 0.0 && adaptivity <= 1.0, "adaptivity must be 0..1");
    initializeOpenVdb();
    // Occupancy as -1 inside, 0 (background) outside: the level-set sign
    // convention volumeToMesh winds outward.  Grid voxel (i,j,k) is ours, so
    // the grid's transform puts index points at our voxel centres.
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setTransform(toOpenVdbTransform(volume.transform()));
    {
        auto acc = grid->getAccessor();
        volume.forEachActive([&](const Coord& c, Rgba8) { acc.setValue(openvdb::Coord(c.x, c.y, c.z), -1.0f); });
    }
    // Room outside the voxels for the blur and the surface to live in.
    openvdb::tools::dilateActiveValues(grid->tree(), smoothing + 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::IGNORE_TILES);
    if (smoothing > 0) openvdb::tools::Filter<openvdb::FloatGrid>(*grid).gaussian(smoothing, 1);

    // The surface lies half way between the deepest inside value and empty.
    // A solid keeps -1 inside (iso -0.5, where the occupancy steps); the blur
    // leaves a one-voxel shell (surface voxels of a mesh, a level set's band)
    // far shallower, and a fixed -0.5 would cut nothing at all: half of its
    // own depth closes a surface around the shell on either side.
    float deepest = 0.0f;
    for (auto it = grid->cbeginValueOn(); it; ++it) deepest = std::min(deepest, *it);
    if (!(deepest < 0.0f)) return Mesh();
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.5 * double(deepest), adaptivity);

    Mesh mesh;
    mesh.positions.reserve(points.size());
    mesh.vertexColours.reserve(points.size());
    for (const auto& p : points) {
        const DVec3 world(p.x(), p.y(), p.z());
        mesh.positions.push_back(world);
        mesh.vertexColours.push_back(nearestColour(volume, volume.transform().worldToIndex(world)));
    }
    // With the level-set sign (negative inside) OpenVDB winds its polygons
    // counter-clockwise seen from outside, as OBJ expects (the tests check
    // the signed volume).
    for (const auto& t : triangles) mesh.triangles.push_back({t[0], t[1], t[2]});
    for (const auto& q : quads) {
        mesh.triangles.push_back({q[0], q[1], q[2]});
        mesh.triangles.push_back({q[0], q[2], q[3]});
    }
    return mesh;
}

} // namespace vdbvox
