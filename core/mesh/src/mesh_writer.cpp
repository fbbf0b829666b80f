// mesh_writer.cpp — OBJ and PLY writers with per-vertex colours (host).
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <string>

namespace vdbvox {

namespace {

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
