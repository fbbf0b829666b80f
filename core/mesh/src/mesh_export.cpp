// mesh_export.cpp — blocky and cell-cube meshes from voxels, OBJ/PLY writers (host).
#include "vdbvox/mesh/mesh_export.h"
#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/transform.h"
#include "vdbvox/volume/volume.h"

#include <array>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <map>
#include <unordered_map>

namespace vdbvox {

namespace {

/// Index-space corner offsets of each cube face, counter-clockwise seen from
/// outside (so the normal points away from the voxel), and the face's neighbour.
struct FaceInfo {
    Coord neighbour;
    std::array<std::array<int, 3>, 4> corners;
};
constexpr FaceInfo kFaces[6] = {
    {Coord(-1, 0, 0), {{{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}}},
    {Coord(1, 0, 0), {{{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}}},
    {Coord(0, -1, 0), {{{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}}},
    {Coord(0, 1, 0), {{{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}}}},
    {Coord(0, 0, -1), {{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}}},
    {Coord(0, 0, 1), {{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}}},
};

/// Accumulates quads, sharing vertices with equal index position and colour.
class QuadMesher {
public:
    explicit QuadMesher(const Transform& xform) : mXform(xform) {}

    /// A quad at index-space corner `base` scaled by `size` along each axis.
    void addFace(const Coord& base, int64_t size, const FaceInfo& face, Rgba8 colour)
    {
        uint32_t idx[4];
        for (int k = 0; k < 4; ++k) {
            const auto& c = face.corners[size_t(k)];
            idx[k] = vertex(int64_t(base.x) + c[0] * size, int64_t(base.y) + c[1] * size, int64_t(base.z) + c[2] * size,
                            colour);
        }
        mMesh.triangles.push_back({idx[0], idx[1], idx[2]});
        mMesh.triangles.push_back({idx[0], idx[2], idx[3]});
    }
    Mesh take() { return std::move(mMesh); }

private:
    struct Key {
        int64_t x, y, z;
        uint32_t colour;
        bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z && colour == o.colour; }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const
        {
            uint64_t h = uint64_t(k.x) * 0x9e3779b97f4a7c15ull ^ uint64_t(k.y) * 0xc2b2ae3d27d4eb4full ^
                         uint64_t(k.z) * 0x165667b19e3779f9ull ^ uint64_t(k.colour);
            return size_t(h ^ (h >> 29));
        }
    };
    uint32_t vertex(int64_t x, int64_t y, int64_t z, Rgba8 colour)
    {
        const auto [it, inserted] = mVertices.emplace(Key{x, y, z, colour.packed()}, uint32_t(mMesh.positions.size()));
        if (inserted) {
            mMesh.positions.push_back(mXform.indexToWorld(DVec3(double(x), double(y), double(z))));
            mMesh.vertexColours.push_back(colour);
        }
        return it->second;
    }

    Transform mXform;
    Mesh mMesh;
    std::unordered_map<Key, uint32_t, KeyHash> mVertices;
};

} // namespace

Mesh blockyMesh(const Volume& volume)
{
    QuadMesher mesher(volume.transform());
    volume.forEachActive([&](const Coord& c, Rgba8 value) {
        for (const FaceInfo& face : kFaces) {
            const Coord n = c + face.neighbour;
            if (volume.extent().contains(n) && !volume.getVoxel(n).isEmpty()) continue;
            mesher.addFace(c, 1, face, value);
        }
    });
    throwIfInterrupted("meshing");
    return mesher.take();
}

Mesh cellCubesMesh(const Volume& volume, const Coord& origin, int level)
{
    VDBVOX_CHECK(level >= 0 && level <= 30, "cell level ", level, " is outside 0..30");
    struct Sum {
        uint64_t r = 0, g = 0, b = 0, a = 0, n = 0;
    };
    std::map<Coord, Sum> cells; // ordered: the output does not depend on the backend's visiting order
    volume.forEachActive([&](const Coord& c, Rgba8 v) {
        const Coord rel = c - origin;
        Sum& s = cells[Coord(rel.x >> level, rel.y >> level, rel.z >> level)];
        s.r += v.r(), s.g += v.g(), s.b += v.b(), s.a += v.a(), ++s.n;
    });
    QuadMesher mesher(volume.transform());
    const int64_t size = int64_t(1) << level;
    for (const auto& [cell, s] : cells) {
        const Rgba8 mean(uint8_t(s.r / s.n), uint8_t(s.g / s.n), uint8_t(s.b / s.n), 255);
        const Coord base(origin.x + int32_t(cell.x * size), origin.y + int32_t(cell.y * size),
                         origin.z + int32_t(cell.z * size));
        for (const FaceInfo& face : kFaces) mesher.addFace(base, size, face, mean);
    }
    return mesher.take();
}

} // namespace vdbvox
