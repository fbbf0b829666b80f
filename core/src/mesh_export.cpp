// mesh_export.cpp — blocky and cell-cube meshes from voxels, OBJ/PLY writers (host).
#include "vdbvox/mesh_export.h"
#include "vdbvox/binary_io.h"
#include "vdbvox/error.h"
#include "vdbvox/system.h"
#include "vdbvox/transform.h"
#include "vdbvox/volume.h"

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

std::string formatFloat(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

void writeObj(const Mesh& mesh, const std::string& path)
{
    AtomicFileWriter out(path);
    std::string text = "# written by vdbvox: " + std::to_string(mesh.positions.size()) + " vertices, " +
                       std::to_string(mesh.triangles.size()) + " triangles; vertex colours as 'v x y z r g b'\n";
    const bool colours = mesh.vertexColours.size() == mesh.positions.size();
    auto flush = [&] {
        out.write(text.data(), text.size());
        text.clear();
    };
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const DVec3& p = mesh.positions[i];
        text += "v " + formatFloat(p.x) + " " + formatFloat(p.y) + " " + formatFloat(p.z);
        if (colours) {
            const Rgba8 c = mesh.vertexColours[i];
            char buf[48];
            std::snprintf(buf, sizeof buf, " %.4f %.4f %.4f", c.rf(), c.gf(), c.bf());
            text += buf;
        }
        text += '\n';
        if (text.size() > (1 << 20)) flush();
    }
    for (const auto& t : mesh.triangles) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
        text += buf;
        if (text.size() > (1 << 20)) flush();
    }
    flush();
    out.commit();
}

void writePly(const Mesh& mesh, const std::string& path)
{
    AtomicFileWriter out(path);
    const bool colours = mesh.vertexColours.size() == mesh.positions.size();
    std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by vdbvox\n";
    header += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
    header += "property float x\nproperty float y\nproperty float z\n";
    if (colours) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    header += "element face " + std::to_string(mesh.triangles.size()) + "\n";
    header += "property list uchar int vertex_indices\nend_header\n";
    out.write(header.data(), header.size());
    // Little-endian on every platform we build for (x86-64, aarch64); the
    // static check keeps a big-endian port from writing wrong files silently.
    static_assert(sizeof(float) == 4, "PLY float is 32-bit");
    const uint16_t probe = 1;
    uint8_t first = 0;
    std::memcpy(&first, &probe, 1);
    VDBVOX_CHECK(first == 1, path, ": the PLY writer assumes a little-endian host");
    std::vector<uint8_t> buf;
    buf.reserve(1 << 20);
    auto put = [&](const void* p, size_t n) {
        const auto* b = static_cast<const uint8_t*>(p);
        buf.insert(buf.end(), b, b + n);
        if (buf.size() > (1 << 20)) {
            out.write(buf.data(), buf.size());
            buf.clear();
        }
    };
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const float xyz[3] = {float(mesh.positions[i].x), float(mesh.positions[i].y), float(mesh.positions[i].z)};
        put(xyz, sizeof xyz);
        if (colours) {
            const Rgba8 c = mesh.vertexColours[i];
            const uint8_t rgb[3] = {c.r(), c.g(), c.b()};
            put(rgb, 3);
        }
    }
    for (const auto& t : mesh.triangles) {
        const uint8_t n = 3;
        put(&n, 1);
        const int32_t idx[3] = {int32_t(t[0]), int32_t(t[1]), int32_t(t[2])};
        put(idx, sizeof idx);
    }
    out.write(buf.data(), buf.size());
    out.commit();
}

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

bool isWritableMeshFile(const std::string& path)
{
    const std::string ext = lowerExtension(path);
    return ext == ".obj" || ext == ".ply";
}

void writeMesh(const Mesh& mesh, const std::string& path)
{
    const std::string ext = lowerExtension(path);
    if (ext == ".obj") writeObj(mesh, path);
    else if (ext == ".ply") writePly(mesh, path);
    else throw UsageError(path + ": meshes are written as .obj or .ply");
}

} // namespace vdbvox
