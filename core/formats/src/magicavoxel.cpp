// magicavoxel.cpp — .vox chunks, checked against the file size (host).
#include "vdbvox/formats/magicavoxel.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <map>
#include <utility>
#include <vector>

namespace vdbvox {

Rgba8 magicaVoxelDefaultColour(int index)
{
    // The default palette is structured: after the empty entry come the 6x6x6
    // "web" cube over ff,cc,99,66,33,00 (red slowest, blue fastest) without
    // black, then ten-step ramps ee..11 of red, green, blue and grey.
    if (index <= 0 || index > 255) return Rgba8();
    static const uint8_t cube[6] = {0xff, 0xcc, 0x99, 0x66, 0x33, 0x00};
    static const uint8_t ramp[10] = {0xee, 0xdd, 0xbb, 0xaa, 0x88, 0x77, 0x55, 0x44, 0x22, 0x11};
    if (index <= 215) {
        const int i = index - 1;
        return Rgba8(cube[i / 36], cube[(i / 6) % 6], cube[i % 6], 255);
    }
    const int r = index - 216, which = r / 10;
    const uint8_t v = ramp[r % 10];
    switch (which) {
    case 0: return Rgba8(v, 0, 0, 255);
    case 1: return Rgba8(0, v, 0, 255);
    case 2: return Rgba8(0, 0, v, 255);
    default: return Rgba8(v, v, v, 255);
    }
}

bool isMagicaVoxelFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    char magic[4] = {};
    return in.read(magic, 4) && std::memcmp(magic, "VOX ", 4) == 0;
}

namespace {

struct Model {
    int32_t size[3] = {0, 0, 0};
    std::vector<std::array<uint8_t, 4>> voxels; ///< x, y, z, colour index
};

int32_t readInt(BinaryReader& in, const char* what)
{
    return in.readPod<int32_t>(what);
}

} // namespace

std::unique_ptr<Volume> readMagicaVoxel(const std::string& path, const BackendEntry& backend)
{
    BinaryReader in(path);
    char magic[4];
    in.read(magic, 4, "the 'VOX ' magic");
    if (std::memcmp(magic, "VOX ", 4) != 0) in.fail(0, "not a MagicaVoxel file: it must start with 'VOX '");
    const int32_t version = readInt(in, "the version");
    if (version < 150 || version > 300)
        in.fail(4, detail::concat("version ", version, " is not one this reader knows (150..300)"));
    char id[4];
    in.read(id, 4, "the MAIN chunk id");
    if (std::memcmp(id, "MAIN", 4) != 0) in.fail(8, "expected the MAIN chunk");
    const int32_t mainContent = readInt(in, "the MAIN content size"),
                  mainChildren = readInt(in, "the MAIN children size");
    if (mainContent < 0 || mainChildren < 0 || size_t(mainContent) + size_t(mainChildren) > in.remaining())
        in.fail(12, detail::concat("MAIN chunk sizes ", mainContent, " + ", mainChildren, " exceed the ",
                                   in.remaining(), " bytes that follow"));
    in.seek(in.offset() + size_t(mainContent));
    const size_t end = in.offset() + size_t(mainChildren);

    std::vector<Model> models;
    bool havePalette = false;
    std::array<Rgba8, 256> palette{};
    while (in.offset() < end) {
        const size_t at = in.offset();
        if (end - at < 12) in.fail(at, "a chunk header runs past the end of MAIN");
        in.read(id, 4, "a chunk id");
        const int32_t n = readInt(in, "a chunk content size"), m = readInt(in, "a chunk children size");
        if (n < 0 || m < 0 || size_t(n) + size_t(m) > end - in.offset())
            in.fail(at + 4, detail::concat("chunk '", std::string(id, 4), "' declares ", n, " + ", m,
                                           " bytes, more than the ", end - in.offset(), " left in MAIN"));
        const size_t contentStart = in.offset();
        if (std::memcmp(id, "SIZE", 4) == 0) {
            if (n < 12) in.fail(at, "SIZE chunk shorter than 12 bytes");
            Model model;
            for (int a = 0; a < 3; ++a) {
                model.size[a] = readInt(in, "a model size");
                if (model.size[a] < 1 || model.size[a] > 2048)
                    in.fail(contentStart + 4 * size_t(a),
                            detail::concat("model size ", model.size[a], " is outside 1..2048"));
            }
            models.push_back(model);
        } else if (std::memcmp(id, "XYZI", 4) == 0) {
            if (models.empty() || !models.back().voxels.empty()) in.fail(at, "an XYZI chunk without its SIZE chunk");
            const int32_t count = readInt(in, "the voxel count");
            if (count < 0 || int64_t(count) * 4 > int64_t(n) - 4)
                in.fail(contentStart,
                        detail::concat("XYZI declares ", count, " voxels but holds room for ", (n - 4) / 4));
            Model& model = models.back();
            model.voxels.resize(size_t(count));
            for (int32_t i = 0; i < count; ++i) {
                in.read(model.voxels[size_t(i)].data(), 4, "a voxel");
                const auto& v = model.voxels[size_t(i)];
                for (int a = 0; a < 3; ++a)
                    if (v[size_t(a)] >= model.size[a])
                        in.fail(in.offset() - 4, detail::concat("voxel (", int(v[0]), ",", int(v[1]), ",", int(v[2]),
                                                                ") is outside its model of ", model.size[0], "x",
                                                                model.size[1], "x", model.size[2]));
                if (v[3] == 0) in.fail(in.offset() - 1, "palette index 0 (empty) used by a voxel; indices are 1..255");
            }
        } else if (std::memcmp(id, "RGBA", 4) == 0) {
            if (n < 1024) in.fail(at, detail::concat("RGBA chunk of ", n, " bytes, expected 1024"));
            for (int i = 0; i < 255; ++i) {
                uint8_t c[4];
                in.read(c, 4, "a palette entry");
                palette[size_t(i) + 1] = Rgba8(c[0], c[1], c[2], c[3]);
            }
            havePalette = true;
        }
        // Everything else (PACK, scene graph, materials...) and any remainder: skip.
        in.seek(contentStart + size_t(n) + size_t(m));
    }
    if (models.empty()) in.fail(8, "the file holds no model (no SIZE chunk)");

    std::vector<VoxelRecord> records;
    int32_t xOffset = 0, maxY = 0, maxZ = 0;
    for (const Model& model : models) {
        for (const auto& v : model.voxels) {
            const int idx = v[3];
            Rgba8 colour = havePalette ? palette[size_t(idx)] : magicaVoxelDefaultColour(idx);
            if (colour.isEmpty()) colour = Rgba8(colour.r(), colour.g(), colour.b(), 255); // alpha 0 would erase it
            // z-up to y-up, right-handed: (x, z, sizeY - 1 - y).
            records.push_back({Coord(xOffset + v[0], v[2], model.size[1] - 1 - v[1]), colour});
        }
        xOffset += model.size[0] + 1;
        maxY = std::max(maxY, model.size[2]);
        maxZ = std::max(maxZ, model.size[1]);
    }
    auto vol = backend.create(CoordBBox::fromDim(std::max(1, xOffset - 1), maxY, maxZ), Transform(1.0, DVec3(0.0)));
    vol->insertBatch(records.data(), records.size());
    return vol;
}

void writeMagicaVoxel(const Volume& volume, const std::string& path)
{
    const CoordBBox e = volume.extent();
    const int64_t sx = e.dim(0), sy = e.dim(2), sz = e.dim(1); // ours (x, y, z) -> vox (x, z', y)
    VDBVOX_CHECK(sx <= 256 && sy <= 256 && sz <= 256, path,
                 ": MagicaVoxel models hold at most 256^3 voxels; this volume is ", e.dim(0), "x", e.dim(1), "x",
                 e.dim(2));
    // Palette: exact when at most 255 colours, else the 255 most common, each
    // voxel mapped to the nearest of them.
    std::map<uint32_t, uint64_t> counts;
    volume.forEachActive([&](const Coord&, Rgba8 v) { ++counts[v.packed()]; });
    std::vector<std::pair<uint64_t, uint32_t>> byCount;
    for (const auto& [c, n] : counts) byCount.push_back({n, c});
    std::sort(byCount.begin(), byCount.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    if (byCount.size() > 255) byCount.resize(255);
    std::vector<Rgba8> palette;
    std::map<uint32_t, uint8_t> indexOf;
    for (const auto& [n, c] : byCount) {
        indexOf[c] = uint8_t(palette.size() + 1);
        palette.push_back(Rgba8(c));
    }
    auto nearest = [&](Rgba8 v) {
        const auto it = indexOf.find(v.packed());
        if (it != indexOf.end()) return it->second;
        int best = 0;
        long bestD = -1;
        for (size_t i = 0; i < palette.size(); ++i) {
            const long dr = long(palette[i].r()) - v.r(), dg = long(palette[i].g()) - v.g(),
                       db = long(palette[i].b()) - v.b();
            const long d = dr * dr + dg * dg + db * db;
            if (bestD < 0 || d < bestD) {
                bestD = d;
                best = int(i);
            }
        }
        return uint8_t(best + 1);
    };
    std::vector<uint8_t> xyzi;
    uint32_t count = 0;
    volume.forEachActive([&](const Coord& c, Rgba8 v) {
        const int64_t x = c.x - e.min.x, y = c.y - e.min.y, z = c.z - e.min.z;
        xyzi.push_back(uint8_t(x));
        xyzi.push_back(uint8_t(sy - 1 - z));
        xyzi.push_back(uint8_t(y));
        xyzi.push_back(nearest(v));
        ++count;
    });
    std::vector<uint8_t> body;
    auto put32 = [&](int32_t v) {
        uint8_t b[4];
        std::memcpy(b, &v, 4);
        body.insert(body.end(), b, b + 4);
    };
    auto chunk = [&](const char* id, int32_t n) {
        body.insert(body.end(), id, id + 4);
        put32(n);
        put32(0);
    };
    chunk("SIZE", 12);
    put32(int32_t(sx));
    put32(int32_t(sy));
    put32(int32_t(sz));
    chunk("XYZI", int32_t(4 + xyzi.size()));
    put32(int32_t(count));
    body.insert(body.end(), xyzi.begin(), xyzi.end());
    chunk("RGBA", 1024);
    for (int i = 0; i < 256; ++i) {
        const Rgba8 c = i < int(palette.size()) ? palette[size_t(i)] : Rgba8();
        const uint8_t rgba[4] = {c.r(), c.g(), c.b(), c.a()};
        body.insert(body.end(), rgba, rgba + 4);
    }
    AtomicFileWriter out(path);
    out.write("VOX ", 4);
    out.writePod(int32_t(150));
    out.write("MAIN", 4);
    out.writePod(int32_t(0));
    out.writePod(int32_t(body.size()));
    out.write(body.data(), body.size());
    out.commit();
}

void registerMagicaVoxelFormat(BackendRegistry& registry)
{
    registry.add(
        fileFormatEntry("vox", "MagicaVoxel models (read into the octree backend, written from any volume up to 256^3)",
                        ".vox", &isMagicaVoxelFile, &readMagicaVoxel, &writeMagicaVoxel));
}

} // namespace vdbvox
