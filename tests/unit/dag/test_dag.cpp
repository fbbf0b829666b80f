// test_dag.cpp — the sparse voxel DAG backend: sharing, canonical bytes,
// colour coding, round trips, parity with the octree, hostile files.
// (The shared behaviour of every backend is in test_backend_conformance.cpp.)
#include "test_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/volume/dense_volume.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <random>

using namespace vdbvox;

namespace {

/// The .svdag header (docs/FORMATS.md): payload bytes at 80, its checksum
/// at 88, the header's checksum (over bytes 0..95) at 96.
constexpr size_t kHeaderBytes = 104;

/// A sphere shell of radius r in a res^3 grid, coloured by `colourOf(c)`.
template <class ColourOf>
std::vector<VoxelRecord> shell(int res, double r, ColourOf colourOf)
{
    std::vector<VoxelRecord> out;
    const double c = res / 2.0;
    for (int z = 0; z < res; ++z)
        for (int y = 0; y < res; ++y)
            for (int x = 0; x < res; ++x) {
                const double d = std::sqrt((x + 0.5 - c) * (x + 0.5 - c) + (y + 0.5 - c) * (y + 0.5 - c) +
                                           (z + 0.5 - c) * (z + 0.5 - c));
                if (std::abs(d - r) < 1.0) out.push_back({Coord(x, y, z), colourOf(Coord(x, y, z))});
            }
    return out;
}

Rgba8 grey(const Coord&)
{
    return Rgba8(200, 200, 200, 255);
}
/// Colours that change every few voxels (many blocks code direct or with
/// large local palettes) plus a solid region of one colour (long runs).
Rgba8 varied(const Coord& c)
{
    if (c.z < 20) return Rgba8(30, 140, 90, 255);
    return Rgba8(uint8_t(c.x * 7), uint8_t(c.y * 13), uint8_t((c.x + c.z) / 3), 255);
}

std::unique_ptr<OctreeVolume> octreeOf(int res, const std::vector<VoxelRecord>& voxels)
{
    auto tree = std::make_unique<OctreeVolume>(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
    tree->insertBatch(voxels.data(), voxels.size());
    return tree;
}

std::vector<char> readAll(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void writeAll(const std::string& path, const std::vector<char>& bytes)
{
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}
/// Recomputes the file's checksums after a patch, so the validator (not the
/// checksum) has to find the damage.
void reseal(std::vector<char>& bytes)
{
    uint64_t payload = 0;
    std::memcpy(&payload, bytes.data() + 80, 8);
    const uint64_t sum = checksum64(bytes.data() + kHeaderBytes, size_t(payload));
    std::memcpy(bytes.data() + 88, &sum, 8);
    const uint64_t head = checksum64(bytes.data(), 96);
    std::memcpy(bytes.data() + 96, &head, 8);
}

} // namespace

TEST(Dag, IdenticalSubtreesAreStoredOnce)
{
    // Eight copies of one pattern, one per octant: below the root every
    // octant's subtree is the same node.
    const int res = 64;
    std::vector<VoxelRecord> voxels;
    for (const auto& v : shell(32, 12.0, grey))
        for (int o = 0; o < 8; ++o)
            voxels.push_back({v.coord + Coord((o & 1) * 32, ((o >> 1) & 1) * 32, ((o >> 2) & 1) * 32), v.value});
    const auto tree = octreeOf(res, voxels);
    const auto dag = DagVolume::fromOctree(*tree);
    const DagHeader h = dag->dagView().header;
    EXPECT_EQ(h.levels[5].instances, 8u);
    EXPECT_EQ(h.levels[5].nodeCount, 1u) << "the eight octants share one node";
    EXPECT_EQ(dag->activeVoxelCount(), voxels.size());
    // One colour: the palette alone, no blocks.
    EXPECT_EQ(h.colours.paletteCount, 1u);
    EXPECT_EQ(h.colours.blockCount, 0u);
    EXPECT_LT(dag->memoryBytes() * 4, tree->memoryBytes()) << "sharing must pay: " << dag->memoryBytes();
}

TEST(Dag, TheSameVoxelsGiveTheSameBytes)
{
    const int res = 48;
    auto voxels = shell(res, 17.0, varied);
    const auto a = DagVolume::fromOctree(*octreeOf(res, voxels));
    // Another order, another path (voxel by voxel into a DAG, edits merged
    // through its octree): the same buffer.
    std::mt19937 rng(7);
    std::shuffle(voxels.begin(), voxels.end(), rng);
    DagVolume b(CoordBBox::fromDim(res, res, res), Transform(2.0 / res, DVec3(-1.0)));
    for (const auto& v : voxels) b.setVoxel(v.coord, v.value);
    EXPECT_EQ(a->buffer(), b.buffer());
    // A change makes another buffer (the comparison can fail).
    b.setVoxel(voxels[0].coord, Rgba8());
    EXPECT_NE(a->buffer(), b.buffer());
}

TEST(Dag, EveryColourDecodesToItsVoxel)
{
    const int res = 48;
    const auto voxels = shell(res, 17.0, varied);
    const auto dag = DagVolume::fromOctree(*octreeOf(res, voxels));
    const DagHeader h = dag->dagView().header;
    ASSERT_GT(h.colours.paletteCount, 64u) << "the test must exercise direct and local blocks";
    ASSERT_GT(h.colours.blockCount, 1u);
    for (const auto& v : voxels) ASSERT_EQ(dag->getVoxel(v.coord), v.value) << v.coord.x << "," << v.coord.y;
    std::map<Coord, Rgba8> seen;
    dag->forEachActive([&](const Coord& c, Rgba8 value) { EXPECT_TRUE(seen.emplace(c, value).second); });
    EXPECT_EQ(seen.size(), voxels.size());
    // Lossless and smaller than 32 bits per voxel even for these colours.
    EXPECT_LT(8.0 * double(dag->colourBytes()) / double(voxels.size()), 32.0);
}

TEST(Dag, FilesRoundTripWithTheirExtentAndTransform)
{
    test::TempDir dir;
    const int res = 40;
    const auto voxels = shell(res, 14.0, varied);
    DagVolume dag(CoordBBox(Coord(-5, 2, 7), Coord(34, 41, 30)), Transform(0.25, DVec3(1.0, 2.0, 3.0)));
    for (const auto& v : voxels)
        if (dag.extent().contains(v.coord + Coord(-5, 2, 7))) dag.setVoxel(v.coord + Coord(-5, 2, 7), v.value);
    const std::string path = dir.file("s.svdag");
    dag.save(path);
    const auto back = BackendRegistry::global().open(path);
    ASSERT_STREQ(back->backendName(), "dag");
    EXPECT_EQ(back->extent(), dag.extent());
    EXPECT_EQ(back->transform().voxelSize(), 0.25);
    EXPECT_EQ(dynamic_cast<const DagVolume&>(*back).buffer(), dag.buffer());
    // Through the octree and back: the same bytes again.
    const auto tree = dag.toOctree();
    EXPECT_EQ(tree->activeVoxelCount(), dag.activeVoxelCount());
    EXPECT_EQ(DagVolume::fromOctree(*tree)->buffer(), dag.buffer());
    // And through dense, as any conversion goes.
    const auto dense = convertVolume(dag, BackendRegistry::global().require("dense"));
    const auto again = convertVolume(*dense, BackendRegistry::global().require("dag"));
    EXPECT_EQ(dynamic_cast<const DagVolume&>(*again).buffer(), dag.buffer());
}

TEST(Dag, RendersTheOctreesPixelsInEveryModeAndAtEveryLevelOfDetail)
{
    const int res = 64;
    std::vector<VoxelRecord> voxels = shell(res, 22.0, varied);
    // A solid block of one colour: uniform cells of every size.
    for (int z = 4; z < 20; ++z)
        for (int y = 4; y < 20; ++y)
            for (int x = 4; x < 20; ++x) voxels.push_back({Coord(x, y, z), Rgba8(90, 60, 200, 255)});
    const auto tree = octreeOf(res, voxels);
    const auto dag = DagVolume::fromOctree(*tree);
    RenderSettings s;
    s.camera = Camera(96, 72, 50.0);
    s.camera.lookAt(DVec3(1.6, 1.2, 2.4), DVec3(0, 0, 0));
    s.lights = {autoLight(tree->worldBounds(), s.camera)};
    s.shadows = true;
    s.threads = 2;
    for (const RenderMode mode : {RenderMode::First, RenderMode::Average, RenderMode::Max, RenderMode::Accumulate}) {
        s.mode = mode;
        const RenderResult a = CpuRenderer().render(tree->view(), tree->transform(), s);
        const RenderResult b = CpuRenderer().render(dag->view(), dag->transform(), s);
        std::string first;
        EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << renderModeName(mode) << ": " << first;
    }
    // Levels of detail cut the same cells; a truncated node shows its first
    // cell's colour (the octree shows the mean), so compare on one colour.
    std::vector<VoxelRecord> oneColour = voxels;
    for (auto& v : oneColour) v.value = Rgba8(200, 180, 160, 255);
    const auto flatTree = octreeOf(res, oneColour);
    const auto flatDag = DagVolume::fromOctree(*flatTree);
    s.mode = RenderMode::First;
    for (int lod = 1; lod <= 3; ++lod) {
        const RenderResult a = CpuRenderer().render(flatTree->octreeView(lod), flatTree->transform(), s);
        const RenderResult b = CpuRenderer().render(flatDag->dagView(lod), flatDag->transform(), s);
        std::string first;
        EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << "lod " << lod << ": " << first;
    }
    const RenderResult full = CpuRenderer().render(flatDag->dagView(0), flatDag->transform(), s);
    const RenderResult coarse = CpuRenderer().render(flatDag->dagView(3), flatDag->transform(), s);
    EXPECT_GT(test::countDifferentPixels(full.image, coarse.image), 100u) << "a coarser level must look coarser";
}

TEST(Dag, EditsRebuildTheMinimalDag)
{
    const int res = 32;
    DagVolume dag(CoordBBox::fromDim(res, res, res), Transform());
    OctreeVolume tree(CoordBBox::fromDim(res, res, res), Transform());
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> pos(0, res - 1), colour(0, 3);
    for (int frame = 0; frame < 4; ++frame) {
        std::vector<VoxelRecord> batch;
        for (int i = 0; i < 300; ++i) {
            const int k = colour(rng);
            batch.push_back(
                {Coord(pos(rng), pos(rng), pos(rng)), k == 0 ? Rgba8() : Rgba8(uint8_t(60 * k), 100, 100, 255)});
        }
        dag.insertBatch(batch.data(), batch.size());
        tree.insertBatch(batch.data(), batch.size());
        EXPECT_EQ(dag.activeVoxelCount(), tree.activeVoxelCount()) << "frame " << frame;
        EXPECT_EQ(dag.buffer(), DagVolume::fromOctree(tree)->buffer()) << "frame " << frame;
    }
}

TEST(DagFile, DamagedFilesAreRefusedWithTheByte)
{
    test::TempDir dir;
    // A multicoloured shell at depth 6: every node stores its cell count.
    const int res = 64;
    const auto dag = DagVolume::fromOctree(*octreeOf(res, shell(res, 25.0, varied)));
    const std::string good = dir.file("good.svdag");
    dag->save(good);
    const std::vector<char> bytes = readAll(good);
    const DagView view = dag->dagView();
    const DagHeader& h = view.header;
    const size_t payload = kHeaderBytes;
    auto wordAt = [&](uint64_t bufferOffset) { return payload + size_t(bufferOffset); };
    ASSERT_EQ(h.depth, 6u);
    ASSERT_GT(h.levels[6].countBits, 0u);
    // Bit `bit` of level L's stream is bit (bit % 8) of its byte bit / 8
    // (LSB-first words, little-endian).
    auto setBits = [&](std::vector<char>& b, int L, uint64_t bit, uint32_t width, uint64_t value) {
        for (uint32_t k = 0; k < width; ++k) {
            char& byte = b[wordAt(h.levels[L].nodesOffset) + size_t((bit + k) / 8)];
            const char mask = char(1u << ((bit + k) % 8));
            byte = ((value >> k) & 1u) ? char(byte | mask) : char(byte & ~mask);
        }
    };
    // A reference above level 4 whose value (a bit offset + 1) can grow by
    // one inside its class: one bit past a node's start, inside the node.
    int refLevel = 0;
    uint64_t valueAt = 0;
    uint32_t width = 0, value = 0;
    for (int L = 6; L >= 4 && !refLevel; --L)
        for (uint64_t at = 0; at < h.levels[L].poolBits && !refLevel; at += view.nodeBits(L, uint32_t(at))) {
            const DagView::Node n = view.decode(L, uint32_t(at));
            // The node's tags come first, then its values (dag_layout.h).
            uint64_t pos = n.refsAt;
            uint32_t tags = n.tags;
            for (uint32_t m = n.internal; m && !refLevel; m &= m - 1u, tags >>= h.levels[L].tagBits) {
                const uint32_t w = h.levels[L].refWidths[tags & ((1u << h.levels[L].tagBits) - 1u)];
                const uint32_t v = view.bits(L, pos, w);
                if (v > 0 && uint64_t(v) + 1 < (uint64_t(1) << w)) {
                    refLevel = L;
                    valueAt = pos;
                    width = w;
                    value = v;
                }
                pos += w;
            }
        }
    ASSERT_NE(refLevel, 0) << "no reference to patch";
    // A level-3 reference in its level's widest class, whose largest value
    // names no level-2 record: out of range.
    uint64_t farAt = 0;
    uint32_t farWidth = 0;
    {
        const DagLevel& l3 = h.levels[3];
        const uint32_t widest = (1u << l3.tagBits) - 1u;
        for (uint64_t at = 0; at < l3.poolBits && !farWidth; at += view.nodeBits(3, uint32_t(at))) {
            const DagView::Node n = view.decode(3, uint32_t(at));
            uint64_t pos = n.refsAt;
            uint32_t tags = n.tags;
            for (uint32_t m = n.internal; m && !farWidth; m &= m - 1u, tags >>= l3.tagBits) {
                const uint32_t tag = tags & widest;
                if (tag == widest) {
                    farAt = pos;
                    farWidth = l3.refWidths[tag];
                }
                pos += l3.refWidths[tag];
            }
        }
    }
    ASSERT_NE(farWidth, 0u);
    const uint64_t farValue = (uint64_t(1) << farWidth) - 1u;
    ASSERT_GT(farValue, uint64_t(h.levels[2].nodeCount)) << "the patch must name no record";
    // The root's first reference's value, and its cell count.
    const DagView::Node root = view.decode(6, 0);
    const uint64_t rootValueAt = root.refsAt;
    const uint32_t rootWidth = h.levels[6].refWidths[root.tags & ((1u << h.levels[6].tagBits) - 1u)];
    // A node's count follows its masks and leaf flag.
    auto countOf = [&](int L, const DagView::Node& n, uint32_t address) {
        return address + 8u + (h.levels[L].hasLeafFlag ? 1u + (n.leaf ? 8u : 0u) : 0u);
    };
    const uint32_t countAt = countOf(6, root, 0);
    struct Case {
        const char* name;
        std::function<void(std::vector<char>&)> damage;
        bool resealed;
        const char* expect;
    };
    const std::vector<Case> cases = {
        {"truncated", [](std::vector<char>& b) { b.resize(b.size() - 9); }, false, "truncated"},
        {"bit flip", [](std::vector<char>& b) { b[b.size() - 5] ^= 4; }, false, "checksum"},
        {"child inside a node",
         // One bit past a node's start: a reference that would misread it.
         [&](std::vector<char>& b) { setBits(b, refLevel, valueAt, width, value + 1); }, true,
         "is not a node of level"},
        {"child out of range", [&](std::vector<char>& b) { setBits(b, 3, farAt, farWidth, farValue); }, true,
         "is not a node of level"},
        {"first child coded as the next node", [&](std::vector<char>& b) { setBits(b, 6, rootValueAt, rootWidth, 0); },
         true, "first child reference"},
        {"count mismatch",
         [&](std::vector<char>& b) {
             const uint64_t cells = root.cells ^ 1u;
             setBits(b, 6, countAt, h.levels[6].countBits, cells);
         },
         true, "cells lie below it"},
        {"count of a level-3 node",
         [&](std::vector<char>& b) {
             const DagView::Node first = view.decode(3, 0);
             const uint32_t at = countOf(3, first, 0);
             setBits(b, 3, at, h.levels[3].countBits, first.cells ^ 1u);
         },
         true, "cells lie below it"},
        {"stream past its bits",
         [&](std::vector<char>& b) {
             // A set bit after the last node of level 3.
             setBits(b, 3, h.levels[3].poolBits, 1, 1);
         },
         true, "not zero"},
        {"colour index out of range",
         [&](std::vector<char>& b) {
             // Every bit of the stream set: indices beyond every palette.
             const size_t at = wordAt(h.colours.streamOffset);
             std::memset(b.data() + at, 0xff, size_t(h.colours.streamWords - 1) * 4);
         },
         true, "outside"},
        {"block offset", [&](std::vector<char>& b) { b[wordAt(h.colours.blocksOffset) + 8] ^= 1; }, true, "follow"},
    };
    ASSERT_GT(h.colours.blockCount, 1u);
    for (const Case& c : cases) {
        std::vector<char> damaged = bytes;
        c.damage(damaged);
        if (c.resealed) reseal(damaged);
        const std::string path = dir.file("t.svdag");
        writeAll(path, damaged);
        try {
            DagVolume::load(path);
            ADD_FAILURE() << c.name << ": loaded";
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
            EXPECT_NE(msg.find("t.svdag"), std::string::npos) << msg;
            EXPECT_NE(msg.find("byte "), std::string::npos) << msg;
        }
    }
    // The undamaged bytes, resealed, still load (the patches did the harm).
    std::vector<char> same = bytes;
    reseal(same);
    writeAll(dir.file("same.svdag"), same);
    EXPECT_EQ(DagVolume::load(dir.file("same.svdag"))->buffer(), dag->buffer());
}
