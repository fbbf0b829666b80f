// magicavoxel.cpp — .vox chunks, checked against the file size (host).
#include "vdbvox/formats/magicavoxel.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

/// Largest model MagicaVoxel stores: its voxel coordinates are bytes.
constexpr int32_t kMaxModelEdge = 256;

struct Model {
    int32_t size[3] = {0, 0, 0};
    std::vector<std::array<uint8_t, 4>> voxels; ///< x, y, z, colour index
};

/// A rotation as the scene graph stores it (one byte, row-major signed
/// permutation; docs in MagicaVoxel's format notes, "ROTATION type").
struct Rotation {
    int index[3] = {0, 1, 2}; ///< row r has its non-zero entry in column index[r]
    int sign[3] = {1, 1, 1};

    static bool fromByte(uint8_t b, Rotation& r)
    {
        r.index[0] = b & 3;
        r.index[1] = (b >> 2) & 3;
        if (r.index[0] > 2 || r.index[1] > 2 || r.index[0] == r.index[1]) return false;
        r.index[2] = 3 - r.index[0] - r.index[1];
        for (int i = 0; i < 3; ++i) r.sign[i] = (b >> (4 + i)) & 1 ? -1 : 1;
        return true;
    }
    /// this * o
    Rotation then(const Rotation& inner) const
    {
        Rotation out;
        for (int i = 0; i < 3; ++i) {
            out.index[i] = inner.index[index[i]];
            out.sign[i] = sign[i] * inner.sign[index[i]];
        }
        return out;
    }
    double apply(const double v[3], int row) const { return sign[row] * v[index[row]]; }
};

/// A placed model: world = translation + rotation * (voxel + 0.5 - size / 2),
/// rounded down — MagicaVoxel rotates a model about its centre, and without
/// rotation this is translation + voxel - floor(size / 2).
struct Instance {
    int32_t model = 0;
    Rotation rotation;
    int64_t translation[3] = {0, 0, 0};
};

int32_t readInt(BinaryReader& in, const char* what)
{
    return in.readPod<int32_t>(what);
}

/// The scene-graph chunks' STRING and DICT types, read within [in.offset(), end).
std::string readString(BinaryReader& in, size_t end)
{
    const size_t at = in.offset();
    const int32_t n = readInt(in, "a string length");
    if (n < 0 || size_t(n) > end - in.offset())
        in.fail(at, detail::concat("a string of ", n, " bytes runs past the end of its chunk"));
    std::string s(size_t(n), '\0');
    in.read(s.data(), size_t(n), "a string");
    return s;
}

std::map<std::string, std::string> readDict(BinaryReader& in, size_t end)
{
    const size_t at = in.offset();
    const int32_t n = readInt(in, "a dictionary size");
    // Each pair takes at least 8 bytes: a count beyond that cannot be true.
    if (n < 0 || size_t(n) * 8 > end - in.offset())
        in.fail(at, detail::concat("a dictionary of ", n, " entries runs past the end of its chunk"));
    std::map<std::string, std::string> d;
    for (int32_t i = 0; i < n; ++i) {
        std::string key = readString(in, end);
        d[std::move(key)] = readString(in, end);
    }
    return d;
}

struct SceneNode {
    enum Kind { Transform, Group, Shape } kind = Group;
    std::vector<int32_t> children; ///< transform: one; group: any
    int32_t model = -1;            ///< shape: its (first frame's) model
    Rotation rotation;             ///< transform
    int64_t translation[3] = {0, 0, 0};
    bool hidden = false;
    size_t offset = 0; ///< of its chunk, for messages
};

/// Every shape reachable from node 0, with the transforms along the way.
void placeShapes(BinaryReader& in, const std::map<int32_t, SceneNode>& nodes, int32_t id, const Rotation& rotation,
                 const int64_t translation[3], int depth, std::vector<Instance>& out)
{
    const auto it = nodes.find(id);
    if (it == nodes.end()) in.fail(8, detail::concat("the scene graph names node ", id, ", which no chunk defines"));
    const SceneNode& node = it->second;
    if (depth > 64) in.fail(node.offset, "the scene graph is deeper than 64 nodes (a cycle?)");
    if (node.hidden) return;
    switch (node.kind) {
    case SceneNode::Transform: {
        // Parent * child: the child's translation is rotated by the parent.
        int64_t t[3];
        const double local[3] = {double(node.translation[0]), double(node.translation[1]), double(node.translation[2])};
        for (int r = 0; r < 3; ++r) t[r] = translation[r] + int64_t(rotation.apply(local, r));
        for (int32_t c : node.children) placeShapes(in, nodes, c, rotation.then(node.rotation), t, depth + 1, out);
        break;
    }
    case SceneNode::Group:
        for (int32_t c : node.children) placeShapes(in, nodes, c, rotation, translation, depth + 1, out);
        break;
    case SceneNode::Shape: {
        Instance inst;
        inst.model = node.model;
        inst.rotation = rotation;
        for (int a = 0; a < 3; ++a) inst.translation[a] = translation[a];
        out.push_back(inst);
        break;
    }
    }
}

/// Where voxel v of model `m` lands in the world (MagicaVoxel's z-up axes).
void placeVoxel(const Instance& inst, const Model& m, const int v[3], int64_t out[3])
{
    const double c[3] = {v[0] + 0.5 - m.size[0] * 0.5, v[1] + 0.5 - m.size[1] * 0.5, v[2] + 0.5 - m.size[2] * 0.5};
    for (int r = 0; r < 3; ++r) out[r] = inst.translation[r] + int64_t(std::floor(inst.rotation.apply(c, r)));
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
    std::map<int32_t, SceneNode> nodes;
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
        const size_t contentEnd = contentStart + size_t(n);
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
        } else if (std::memcmp(id, "nTRN", 4) == 0 || std::memcmp(id, "nGRP", 4) == 0 ||
                   std::memcmp(id, "nSHP", 4) == 0) {
            SceneNode node;
            node.offset = at;
            const int32_t nodeId = readInt(in, "a node id");
            const auto attributes = readDict(in, contentEnd);
            const auto hidden = attributes.find("_hidden");
            node.hidden = hidden != attributes.end() && hidden->second == "1";
            if (id[1] == 'T') {
                node.kind = SceneNode::Transform;
                node.children.push_back(readInt(in, "a transform's child id"));
                readInt(in, "a reserved id");
                readInt(in, "a layer id");
                const int32_t frames = readInt(in, "a frame count");
                if (frames < 1 || size_t(frames) * 4 > contentEnd - in.offset())
                    in.fail(contentStart, detail::concat("a transform with ", frames, " frames"));
                for (int32_t f = 0; f < frames; ++f) {
                    const auto frame = readDict(in, contentEnd);
                    if (f != 0) continue; // the first frame is the still scene
                    if (const auto t = frame.find("_t"); t != frame.end()) {
                        long long x = 0, y = 0, z = 0;
                        char extra = 0;
                        if (std::sscanf(t->second.c_str(), "%lld %lld %lld %c", &x, &y, &z, &extra) != 3 ||
                            std::llabs(x) > (1 << 24) || std::llabs(y) > (1 << 24) || std::llabs(z) > (1 << 24))
                            in.fail(at, "a translation '_t' that is not three integers (|v| <= 2^24)");
                        node.translation[0] = x;
                        node.translation[1] = y;
                        node.translation[2] = z;
                    }
                    if (const auto r = frame.find("_r"); r != frame.end()) {
                        char* stop = nullptr;
                        const long b = std::strtol(r->second.c_str(), &stop, 10);
                        if (*stop != '\0' || b < 0 || b > 255 || !Rotation::fromByte(uint8_t(b), node.rotation))
                            in.fail(at, "a rotation '_r' that is no rotation byte");
                    }
                }
            } else if (id[1] == 'G') {
                const int32_t count = readInt(in, "a group's child count");
                if (count < 0 || size_t(count) * 4 > contentEnd - in.offset())
                    in.fail(contentStart, detail::concat("a group of ", count, " children runs past its chunk"));
                for (int32_t c = 0; c < count; ++c) node.children.push_back(readInt(in, "a child id"));
            } else {
                node.kind = SceneNode::Shape;
                const int32_t count = readInt(in, "a shape's model count");
                if (count < 1 || size_t(count) * 8 > contentEnd - in.offset())
                    in.fail(contentStart, detail::concat("a shape with ", count, " models"));
                node.model = readInt(in, "a model id"); // the first is frame 0 of an animation
                readDict(in, contentEnd);
            }
            if (!nodes.emplace(nodeId, node).second) in.fail(at, detail::concat("node ", nodeId, " is defined twice"));
        }
        // Everything else (PACK, materials, layers, cameras...) and any remainder: skip.
        in.seek(contentStart + size_t(n) + size_t(m));
    }
    if (models.empty()) in.fail(8, "the file holds no model (no SIZE chunk)");

    // The placed models: the scene graph's shapes, or (files without one)
    // every model side by side along x with an empty voxel between them.
    std::vector<Instance> instances;
    if (!nodes.empty()) {
        const int64_t origin[3] = {0, 0, 0};
        placeShapes(in, nodes, 0, Rotation(), origin, 0, instances);
        for (const Instance& inst : instances)
            if (inst.model < 0 || size_t(inst.model) >= models.size())
                in.fail(8, detail::concat("a shape names model ", inst.model, " of ", models.size()));
    } else {
        int64_t x = 0;
        for (size_t i = 0; i < models.size(); ++i) {
            Instance inst;
            inst.model = int32_t(i);
            const Model& m = models[i];
            inst.translation[0] = x + m.size[0] / 2;
            inst.translation[1] = m.size[1] / 2;
            inst.translation[2] = m.size[2] / 2;
            instances.push_back(inst);
            x += m.size[0] + 1;
        }
    }
    if (instances.empty()) in.fail(8, "the scene graph places no visible model");
    // The world box of every placed model (its whole size, voxels or not).
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    for (const Instance& inst : instances) {
        const Model& m = models[size_t(inst.model)];
        for (int corner = 0; corner < 8; ++corner) {
            const int v[3] = {corner & 1 ? m.size[0] - 1 : 0, corner & 2 ? m.size[1] - 1 : 0,
                              corner & 4 ? m.size[2] - 1 : 0};
            int64_t w[3];
            placeVoxel(inst, m, v, w);
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], w[a]);
                hi[a] = std::max(hi[a], w[a]);
            }
        }
    }
    for (int a = 0; a < 3; ++a)
        if (hi[a] - lo[a] + 1 > (int64_t(1) << 20))
            in.fail(8, detail::concat("the scene spans ", hi[a] - lo[a] + 1, " voxels along an axis"));
    // z-up to y-up, right-handed: ours = (x, z, top - y).
    std::vector<VoxelRecord> records;
    for (const Instance& inst : instances) {
        const Model& m = models[size_t(inst.model)];
        for (const auto& v : m.voxels) {
            const int idx = v[3];
            Rgba8 colour = havePalette ? palette[size_t(idx)] : magicaVoxelDefaultColour(idx);
            if (colour.isEmpty()) colour = Rgba8(colour.r(), colour.g(), colour.b(), 255); // alpha 0 would erase it
            const int p[3] = {v[0], v[1], v[2]};
            int64_t w[3];
            placeVoxel(inst, m, p, w);
            records.push_back({Coord(int32_t(w[0] - lo[0]), int32_t(w[2] - lo[2]), int32_t(hi[1] - w[1])), colour});
        }
    }
    auto vol = backend.create(
        CoordBBox::fromDim(int32_t(hi[0] - lo[0] + 1), int32_t(hi[2] - lo[2] + 1), int32_t(hi[1] - lo[1] + 1)),
        Transform(1.0, DVec3(0.0)));
    vol->insertBatch(records.data(), records.size());
    return vol;
}

namespace {

/// The palette of a volume: exact for at most 255 colours, else the 255 most
/// common, each voxel mapped to the nearest of them (index 1..255).
class PaletteMap {
public:
    explicit PaletteMap(const Volume& volume)
    {
        std::map<uint32_t, uint64_t> counts;
        volume.forEachActive([&](const Coord&, Rgba8 v) { ++counts[v.packed()]; });
        std::vector<std::pair<uint64_t, uint32_t>> byCount;
        for (const auto& [c, n] : counts) byCount.push_back({n, c});
        std::sort(byCount.begin(), byCount.end(), [](const auto& a, const auto& b) {
            return a.first != b.first ? a.first > b.first : a.second < b.second;
        });
        if (byCount.size() > 255) byCount.resize(255);
        for (const auto& [n, c] : byCount) {
            mIndex[c] = uint8_t(mPalette.size() + 1);
            mPalette.push_back(Rgba8(c));
        }
    }
    uint8_t operator()(Rgba8 v) const
    {
        const auto it = mIndex.find(v.packed());
        if (it != mIndex.end()) return it->second;
        int best = 0;
        long bestD = -1;
        for (size_t i = 0; i < mPalette.size(); ++i) {
            const long dr = long(mPalette[i].r()) - v.r(), dg = long(mPalette[i].g()) - v.g(),
                       db = long(mPalette[i].b()) - v.b();
            const long d = dr * dr + dg * dg + db * db;
            if (bestD < 0 || d < bestD) {
                bestD = d;
                best = int(i);
            }
        }
        return uint8_t(best + 1);
    }
    const std::vector<Rgba8>& colours() const { return mPalette; }

private:
    std::vector<Rgba8> mPalette;
    std::map<uint32_t, uint8_t> mIndex;
};

/// Chunk writer: ids, sizes and the scene graph's STRING / DICT types.
class ChunkWriter {
public:
    void i32(int32_t v)
    {
        uint8_t b[4];
        std::memcpy(b, &v, 4);
        mBytes.insert(mBytes.end(), b, b + 4);
    }
    void bytes(const void* p, size_t n)
    {
        const auto* b = static_cast<const uint8_t*>(p);
        mBytes.insert(mBytes.end(), b, b + n);
    }
    void string(const std::string& s)
    {
        i32(int32_t(s.size()));
        bytes(s.data(), s.size());
    }
    void dict(const std::vector<std::pair<std::string, std::string>>& entries)
    {
        i32(int32_t(entries.size()));
        for (const auto& [k, v] : entries) {
            string(k);
            string(v);
        }
    }
    /// Starts a chunk; its content size is patched by end().
    void begin(const char* id)
    {
        bytes(id, 4);
        mOpen = mBytes.size();
        i32(0);
        i32(0);
    }
    void end()
    {
        const int32_t n = int32_t(mBytes.size() - mOpen - 8);
        std::memcpy(mBytes.data() + mOpen, &n, 4);
    }
    const std::vector<uint8_t>& data() const { return mBytes; }

private:
    std::vector<uint8_t> mBytes;
    size_t mOpen = 0;
};

/// Root transform 0 -> group 1 -> per model a transform (its translation
/// puts voxel v at the tile's minimum + v) -> a shape.
void writeSceneGraph(ChunkWriter& body, const std::vector<std::array<int64_t, 6>>& placed)
{
    body.begin("nTRN");
    body.i32(0);
    body.dict({});
    body.i32(1);
    body.i32(-1);
    body.i32(-1);
    body.i32(1);
    body.dict({});
    body.end();
    body.begin("nGRP");
    body.i32(1);
    body.dict({});
    body.i32(int32_t(placed.size()));
    for (size_t k = 0; k < placed.size(); ++k) body.i32(int32_t(2 + 2 * k));
    body.end();
    for (size_t k = 0; k < placed.size(); ++k) {
        const auto& p = placed[k];
        const std::string t = detail::concat(p[0] + p[3] / 2, " ", p[1] + p[4] / 2, " ", p[2] + p[5] / 2);
        body.begin("nTRN");
        body.i32(int32_t(2 + 2 * k));
        body.dict({});
        body.i32(int32_t(3 + 2 * k));
        body.i32(-1);
        body.i32(0);
        body.i32(1);
        body.dict({{"_t", t}});
        body.end();
        body.begin("nSHP");
        body.i32(int32_t(3 + 2 * k));
        body.dict({});
        body.i32(1);
        body.i32(int32_t(k));
        body.dict({});
        body.end();
    }
}

} // namespace

void writeMagicaVoxel(const Volume& volume, const std::string& path)
{
    // In MagicaVoxel's z-up axes the volume is X x Y x Z = our x, z, y.
    const CoordBBox e = volume.extent();
    const int64_t size[3] = {e.dim(0), e.dim(2), e.dim(1)};
    for (int a = 0; a < 3; ++a)
        VDBVOX_CHECK(size[a] <= int64_t(1) << 20, path, ": a MagicaVoxel scene of ", size[a],
                     " voxels along an axis is beyond any reader");
    const PaletteMap palette(volume);
    // Models of at most 256^3, one per tile of the volume (empty ones too, so
    // the scene's box is the volume's extent and a round trip keeps every
    // voxel where it was).
    int64_t tiles[3];
    for (int a = 0; a < 3; ++a) tiles[a] = (size[a] + kMaxModelEdge - 1) / kMaxModelEdge;
    const int64_t tileCount = tiles[0] * tiles[1] * tiles[2];
    VDBVOX_CHECK(tileCount <= 65536, path, ": the volume needs ", tileCount, " MagicaVoxel models of 256^3 (at most ",
                 65536, " are written)");
    std::vector<std::vector<std::array<uint8_t, 4>>> tileVoxels{size_t(tileCount)};
    auto tileIndex = [&](const int64_t t[3]) { return size_t((t[2] * tiles[1] + t[1]) * tiles[0] + t[0]); };
    volume.forEachActive([&](const Coord& c, Rgba8 v) {
        const int64_t w[3] = {c.x - e.min.x, size[1] - 1 - (c.z - e.min.z), c.y - e.min.y};
        const int64_t t[3] = {w[0] / kMaxModelEdge, w[1] / kMaxModelEdge, w[2] / kMaxModelEdge};
        tileVoxels[tileIndex(t)].push_back(
            {uint8_t(w[0] % kMaxModelEdge), uint8_t(w[1] % kMaxModelEdge), uint8_t(w[2] % kMaxModelEdge), palette(v)});
    });
    ChunkWriter body;
    std::vector<std::array<int64_t, 6>> placed; // per model: tile minimum and size
    for (int64_t tz = 0; tz < tiles[2]; ++tz)
        for (int64_t ty = 0; ty < tiles[1]; ++ty)
            for (int64_t tx = 0; tx < tiles[0]; ++tx) {
                const int64_t t[3] = {tx, ty, tz};
                int64_t s[3];
                for (int a = 0; a < 3; ++a) s[a] = std::min<int64_t>(kMaxModelEdge, size[a] - t[a] * kMaxModelEdge);
                body.begin("SIZE");
                for (int a = 0; a < 3; ++a) body.i32(int32_t(s[a]));
                body.end();
                const auto& voxels = tileVoxels[tileIndex(t)];
                body.begin("XYZI");
                body.i32(int32_t(voxels.size()));
                for (const auto& v : voxels) body.bytes(v.data(), 4);
                body.end();
                placed.push_back({tx * kMaxModelEdge, ty * kMaxModelEdge, tz * kMaxModelEdge, s[0], s[1], s[2]});
            }
    // The scene graph places the models.  One model needs none, and without
    // it the file is the classic layout every reader takes (py-vox-io
    // refuses any scene-graph chunk).
    if (placed.size() > 1) writeSceneGraph(body, placed);
    body.begin("RGBA");
    for (int i = 0; i < 256; ++i) {
        const Rgba8 c = i < int(palette.colours().size()) ? palette.colours()[size_t(i)] : Rgba8();
        const uint8_t rgba[4] = {c.r(), c.g(), c.b(), c.a()};
        body.bytes(rgba, 4);
    }
    body.end();
    VDBVOX_CHECK(body.data().size() < (size_t(1) << 31), path, ": the scene is too large for a .vox file");
    AtomicFileWriter out(path);
    out.write("VOX ", 4);
    out.writePod(int32_t(150));
    out.write("MAIN", 4);
    out.writePod(int32_t(0));
    out.writePod(int32_t(body.data().size()));
    out.write(body.data().data(), body.data().size());
    out.commit();
}

void registerMagicaVoxelFormat(BackendRegistry& registry)
{
    registry.add(
        fileFormatEntry("vox", "MagicaVoxel models (read into the octree backend, written from any volume up to 256^3)",
                        ".vox", &isMagicaVoxelFile, &readMagicaVoxel, &writeMagicaVoxel));
}

} // namespace vdbvox
