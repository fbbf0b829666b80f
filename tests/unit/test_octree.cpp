// test_octree.cpp — the MX octree: minimality, edits against a dense
// reference, insert/truncate semantics, the .mxo format under damage, and the
// traversal against the dense DDA.
#include "../test_util.h"

#include "vdbvox/binary_io.h"
#include "vdbvox/cpu_renderer.h"
#include "vdbvox/dense_volume.h"
#include "vdbvox/error.h"
#include "vdbvox/octree_volume.h"
#include "vdbvox/procedural.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <tuple>

#include <tbb/global_control.h>

using namespace vdbvox;

namespace {

CoordBBox cube(int n)
{
    return CoordBBox::fromDim(n, n, n);
}

void expectSameVoxels(const Volume& a, const Volume& b)
{
    EXPECT_EQ(a.activeVoxelCount(), b.activeVoxelCount());
    EXPECT_EQ(a.bounds(), b.bounds());
    a.forEachActive([&](const Coord& c, Rgba8 v) { ASSERT_EQ(b.getVoxel(c), v) << c.x << "," << c.y << "," << c.z; });
}

std::vector<char> readAll(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void writeAll(const std::string& path, const std::vector<char>& bytes)
{
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

/// Re-seals a damaged .mxo (payload and header checksums) so that only the
/// structural validation stands between it and the renderer.
void reseal(std::vector<char>& bytes)
{
    const uint64_t payload = checksum64(bytes.data() + 80, bytes.size() - 80);
    std::memcpy(bytes.data() + 64, &payload, 8);
    const uint64_t header = checksum64(bytes.data(), 72);
    std::memcpy(bytes.data() + 72, &header, 8);
}

} // namespace

TEST(Octree, DepthIsTheSmallestCoveringPowerOfTwo)
{
    EXPECT_EQ(OctreeVolume(cube(48), Transform()).depth(), 6);
    EXPECT_EQ(OctreeVolume(cube(64), Transform()).depth(), 6);
    EXPECT_EQ(OctreeVolume(CoordBBox::fromDim(3, 70, 1), Transform()).depth(), 7);
    EXPECT_EQ(OctreeVolume(cube(48), Transform()).extent(), cube(64));
    EXPECT_THROW(OctreeVolume(cube(1 << 21), Transform()), Error);
}

TEST(Octree, RandomEditsAgreeWithDenseAndStayMinimal)
{
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pos(0, 31);
    std::uniform_int_distribution<int> palette(0, 2); // few colours: merges happen
    const Rgba8 colours[3] = {Rgba8(), Rgba8(255, 0, 0, 255), Rgba8(0, 0, 255, 255)};
    DenseVolume dense(cube(32), Transform());
    OctreeVolume tree(cube(32), Transform());
    for (int round = 0; round < 20; ++round) {
        for (int i = 0; i < 400; ++i) {
            const Coord c(pos(rng) / 4 * 4 + pos(rng) % 4, pos(rng), pos(rng) % 8); // clustered
            const Rgba8 v = colours[palette(rng)];
            dense.setVoxel(c, v);
            tree.setVoxel(c, v);
        }
        expectSameVoxels(dense, tree);
        // Minimal: a tree built afresh from the same voxels, in another order,
        // has exactly the same nodes.
        OctreeVolume rebuilt(cube(32), Transform());
        std::vector<VoxelRecord> records;
        dense.forEachActive([&](const Coord& c, Rgba8 v) { records.push_back({c, v}); });
        std::shuffle(records.begin(), records.end(), rng);
        rebuilt.insertBatch(records.data(), records.size());
        EXPECT_EQ(rebuilt.nodeCounts(), tree.nodeCounts()) << "round " << round;
        EXPECT_EQ(rebuilt.buffer(), tree.buffer()) << "the layout is canonical";
    }
}

// The bulk build sorts in parallel (MSD buckets) and builds the lower levels
// per subtree in parallel; the general path merges edits into an existing
// tree one cell at a time.  Both must give the canonical tree, for packed
// (depth <= 10) and wide (deeper) edit keys, whatever the thread count, with
// "last edit of a voxel wins" across duplicates.
TEST(Octree, ParallelBulkBuildEqualsTheSequentialMerge)
{
    for (const int extent : {256, 1100}) {
        std::mt19937 rng{uint32_t(extent)};
        std::uniform_int_distribution<int> pos(0, extent - 1), palette(0, 2), jitter(0, 3);
        const Rgba8 colours[3] = {Rgba8(255, 0, 0, 255), Rgba8(0, 0, 255, 255), Rgba8(9, 200, 9, 128)};
        std::vector<VoxelRecord> records;
        while (records.size() < 400000) { // blobs of 4^3 (merges) plus scattered singles
            const Coord c(pos(rng), pos(rng), pos(rng));
            const Rgba8 v = colours[palette(rng)];
            if (jitter(rng) == 0) records.push_back({c, v});
            else
                for (int i = 0; i < 64; ++i)
                    records.push_back(
                        {Coord(std::min(extent - 1, c.x / 4 * 4 + i % 4), std::min(extent - 1, c.y / 4 * 4 + i / 4 % 4),
                               std::min(extent - 1, c.z / 4 * 4 + i / 16)),
                         v});
        }
        std::shuffle(records.begin(), records.end(), rng);
        for (size_t i = 0; i < 20000; ++i)
            records.push_back({records[i].coord, colours[(i % 2) + 1]}); // later edits win

        OctreeVolume bulk(cube(extent), Transform());
        bulk.insertBatch(records.data(), records.size());
        ASSERT_GT(bulk.activeVoxelCount(), 100000u);

        OctreeVolume merged(cube(extent), Transform());
        const size_t half = records.size() / 2;
        merged.insertBatch(records.data(), half);
        merged.activeVoxelCount();                                        // the first half goes in by the bulk path ...
        merged.insertBatch(records.data() + half, records.size() - half); // ... the rest by merging
        EXPECT_EQ(merged.buffer(), bulk.buffer()) << "extent " << extent;

        OctreeVolume serial(cube(extent), Transform());
        {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            serial.insertBatch(records.data(), records.size());
            serial.activeVoxelCount();
        }
        EXPECT_EQ(serial.buffer(), bulk.buffer()) << "extent " << extent << ": thread count changed the tree";

        // And the voxels are the edits' (last one wins).
        std::map<std::tuple<int, int, int>, Rgba8> expected;
        for (const VoxelRecord& r : records) expected[{r.coord.x, r.coord.y, r.coord.z}] = r.value;
        EXPECT_EQ(bulk.activeVoxelCount(), expected.size());
        for (const auto& [c, v] : expected)
            ASSERT_EQ(bulk.getVoxel(Coord(std::get<0>(c), std::get<1>(c), std::get<2>(c))), v.normalized());
    }
}

TEST(Octree, IdenticalChildrenMergeIntoTheirParent)
{
    OctreeVolume tree(cube(16), Transform());
    const Rgba8 red(255, 0, 0, 255);
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) tree.setVoxel(Coord(x, y, z), red);
    // One 8^3 uniform cell under the root: the root is the only node.
    EXPECT_EQ(tree.nodeCount(), 1u);
    EXPECT_EQ(tree.activeVoxelCount(), 512u);
    tree.setVoxel(Coord(3, 3, 3), Rgba8(0, 255, 0, 255)); // splits 3 levels: root + 3
    EXPECT_EQ(tree.nodeCount(), 4u);
    tree.setVoxel(Coord(3, 3, 3), red); // and merges back
    EXPECT_EQ(tree.nodeCount(), 1u);
    tree.erase(Coord(0, 0, 0));
    tree.setVoxel(Coord(0, 0, 0), red);
    EXPECT_EQ(tree.nodeCount(), 1u);
    for (int x = 0; x < 16; ++x)
        for (int y = 0; y < 16; ++y)
            for (int z = 0; z < 16; ++z) tree.setVoxel(Coord(x, y, z), red);
    EXPECT_EQ(tree.nodeCount(), 0u) << "a full cube is a single leaf root";
    EXPECT_EQ(tree.getVoxel(Coord(15, 0, 9)), red);
    EXPECT_EQ(tree.bounds(), cube(16));
}

TEST(Octree, ErasingKeepsTheTreeMinimal)
{
    OctreeVolume tree(cube(32), Transform());
    tree.setVoxel(Coord(1, 2, 3), Rgba8(1, 2, 3, 255));
    tree.setVoxel(Coord(30, 30, 30), Rgba8(1, 2, 3, 255));
    const auto before = tree.nodeCount();
    tree.erase(Coord(30, 30, 30));
    OctreeVolume single(cube(32), Transform());
    single.setVoxel(Coord(1, 2, 3), Rgba8(1, 2, 3, 255));
    EXPECT_LT(tree.nodeCount(), before);
    EXPECT_EQ(tree.nodeCount(), single.nodeCount());
    tree.erase(Coord(1, 2, 3));
    EXPECT_EQ(tree.nodeCount(), 0u);
    EXPECT_EQ(tree.activeVoxelCount(), 0u);
    EXPECT_TRUE(tree.bounds().empty());
}

TEST(Octree, InsertSetsAWholeCellAtADepth)
{
    OctreeVolume tree(cube(16), Transform());
    tree.setVoxel(Coord(5, 5, 5), Rgba8(9, 9, 9, 255));
    tree.setVoxel(Coord(12, 1, 1), Rgba8(7, 7, 7, 255));
    // Depth 1 of a depth-4 tree: an 8^3 cell, here the one at the origin.
    tree.insert(Coord(2, 3, 4), 1, Rgba8(200, 100, 0, 255));
    EXPECT_EQ(tree.getVoxel(Coord(5, 5, 5)), Rgba8(200, 100, 0, 255)) << "the region overrides";
    EXPECT_EQ(tree.getVoxel(Coord(0, 7, 7)), Rgba8(200, 100, 0, 255));
    EXPECT_EQ(tree.getVoxel(Coord(12, 1, 1)), Rgba8(7, 7, 7, 255)) << "outside the region untouched";
    EXPECT_EQ(tree.activeVoxelCount(), 513u);
    // Insert inside an existing uniform cell subdivides it.
    tree.insert(Coord(6, 6, 6), 3, Rgba8(0, 0, 0, 0)); // erase a 2^3 cell
    EXPECT_EQ(tree.activeVoxelCount(), 513u - 8u);
    EXPECT_EQ(tree.getVoxel(Coord(7, 7, 7)), Rgba8());
    EXPECT_EQ(tree.getVoxel(Coord(5, 5, 5)), Rgba8(200, 100, 0, 255));
    EXPECT_THROW(tree.insert(Coord(0, 0, 0), 5, Rgba8(1, 1, 1, 1)), Error);
}

TEST(Octree, TruncateAveragesChildren)
{
    OctreeVolume tree(cube(8), Transform());
    // One 2^3 cell with two voxels: red and blue; after truncating to depth 2
    // (cells of 2 voxels) it is one cell of their average.
    tree.setVoxel(Coord(0, 0, 0), Rgba8(200, 0, 0, 255));
    tree.setVoxel(Coord(1, 1, 1), Rgba8(0, 0, 100, 155));
    tree.setVoxel(Coord(6, 6, 6), Rgba8(10, 20, 30, 255)); // alone in another cell
    tree.truncate(2);
    const Rgba8 expected(100, 0, 50, 205);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(tree.getVoxel(Coord(i & 1, (i >> 1) & 1, (i >> 2) & 1)), expected);
    EXPECT_EQ(tree.getVoxel(Coord(7, 7, 7)), Rgba8(10, 20, 30, 255));
    EXPECT_EQ(tree.activeVoxelCount(), 16u);
    // The LOD view gives the same answer without changing the tree.
    OctreeVolume again(cube(8), Transform());
    again.setVoxel(Coord(0, 0, 0), Rgba8(200, 0, 0, 255));
    again.setVoxel(Coord(1, 1, 1), Rgba8(0, 0, 100, 155));
    EXPECT_EQ(again.octreeView(1).value(Coord(1, 0, 1)), expected);
    EXPECT_EQ(again.octreeView(0).value(Coord(1, 0, 1)), Rgba8());
}

TEST(Octree, RenderMatchesDenseForSolidAndLodCells)
{
    DenseVolume dense(cube(64), Transform(2.0 / 64, DVec3(-1.0)));
    OctreeVolume tree(cube(64), Transform(2.0 / 64, DVec3(-1.0)));
    for (const char* shape : {"sphere", "box"}) {
        generateInto(dense, *makeShape(shape, {}), Rgba8(100, 180, 40, 255));
        generateInto(tree, *makeShape(shape, {}), Rgba8(100, 180, 40, 255));
    }
    RenderSettings s;
    s.camera = autoFrameCamera(dense, 96, 64, 45.0);
    s.lights = {autoLight(dense, s.camera)};
    s.shadows = true;
    for (RenderMode mode : {RenderMode::First, RenderMode::Accumulate}) {
        s.mode = mode;
        const RenderResult a = CpuRenderer().render(dense, s), b = CpuRenderer().render(tree, s);
        std::string first;
        // First hit and shading are exact.  Accumulate composites one span per
        // uniform cell instead of one per voxel: (1-a)^L versus L factors of
        // (1-a) differ by float rounding only.
        if (mode == RenderMode::First) {
            EXPECT_EQ(test::countDifferentPixels(a.image, b.image, &first), 0u) << first;
        } else {
            float maxDiff = 0.0f;
            for (size_t i = 0; i < a.image.pixels().size(); ++i)
                for (int c = 0; c < 4; ++c)
                    maxDiff = std::max(maxDiff, std::abs(a.image.pixels()[i][c] - b.image.pixels()[i][c]));
            EXPECT_LT(maxDiff, 1e-4f);
        }
        EXPECT_LT(b.totalSteps, a.totalSteps) << "uniform cells are skipped in one step";
    }
}

TEST(OctreeFile, RoundTripIsBitExact)
{
    test::TempDir dir;
    OctreeVolume tree(CoordBBox(Coord(-20, 5, 0), Coord(40, 30, 60)), Transform(0.5, DVec3(1, 2, 3)));
    generateInto(tree, *makeShape("torus", {}), Rgba8(10, 20, 30, 255));
    tree.setVoxel(Coord(-20, 5, 0), Rgba8(1, 1, 1, 1));
    tree.save(dir.file("t.mxo"));
    const auto back = OctreeVolume::load(dir.file("t.mxo"));
    EXPECT_EQ(back->buffer(), tree.buffer());
    EXPECT_EQ(back->transform(), tree.transform());
    EXPECT_EQ(back->extent(), tree.extent());
    back->save(dir.file("u.mxo"));
    EXPECT_EQ(readAll(dir.file("t.mxo")), readAll(dir.file("u.mxo")));
}

TEST(OctreeFile, DamagedFilesAreRejectedWithAReason)
{
    test::TempDir dir;
    OctreeVolume tree(cube(64), Transform());
    generateInto(tree, *makeShape("torus", {}), Rgba8(10, 20, 30, 255));
    tree.setVoxel(Coord(1, 1, 1), Rgba8(200, 20, 30, 255));
    const std::string path = dir.file("t.mxo");
    tree.save(path);
    const auto good = readAll(path);
    ASSERT_GT(good.size(), 80u + sizeof(OctreeHeader) + 64);
    const size_t payload = 80;
    const size_t levelsField = payload + offsetof(OctreeHeader, levels);
    const size_t rootLevel = levelsField + sizeof(OctreeLevel) * 6; // depth 6

    struct Case {
        const char* name;
        std::function<void(std::vector<char>&)> damage;
        bool resealIt;
        const char* expect;
    };
    auto putU32 = [](std::vector<char>& b, size_t at, uint32_t v) { std::memcpy(b.data() + at, &v, 4); };
    auto putU64 = [](std::vector<char>& b, size_t at, uint64_t v) { std::memcpy(b.data() + at, &v, 8); };
    const std::vector<Case> cases = {
        {"truncated", [](std::vector<char>& b) { b.resize(b.size() - 9); }, false, "truncated"},
        {"header only", [](std::vector<char>& b) { b.resize(40); }, false, "truncated"},
        {"wrong magic", [](std::vector<char>& b) { b[1] = 'Q'; }, false, "wrong magic"},
        {"bit flip", [](std::vector<char>& b) { b[b.size() - 5] ^= 4; }, false, "checksum"},
        {"depth too large", [&](std::vector<char>& b) { putU32(b, payload, 40); }, true, "depth 40"},
        {"node count too large", [&](std::vector<char>& b) { putU32(b, rootLevel, 0x7fffffff); }, true, "nodes"},
        {"leaf count too large", [&](std::vector<char>& b) { putU32(b, rootLevel + 4, 0xffffffffu); }, true,
         "leaf count"},
        {"offset out of range", [&](std::vector<char>& b) { putU64(b, rootLevel + 8, uint64_t(1) << 40); }, true,
         "arrays"},
        {"voxel count lies",
         [&](std::vector<char>& b) { putU64(b, payload + offsetof(OctreeHeader, activeVoxels), 5); }, true, "voxels"},
        {"mask of a missing child",
         [&](std::vector<char>& b) {
             // Root group: give the root an extra node child that no level holds.
             uint64_t masks;
             const size_t groups = payload + sizeof(OctreeHeader);
             std::memcpy(&masks, b.data() + groups, 8);
             for (int c = 0; c < 8; ++c)
                 if (!(masks & (1u << c))) {
                     masks |= 1u << c;
                     break;
                 }
             std::memcpy(b.data() + groups, &masks, 8);
         },
         true, "node"},
        {"bounds lie", [&](std::vector<char>& b) { putU32(b, payload + offsetof(OctreeHeader, boundsMax), 63); }, true,
         "bounds"},
    };
    for (const Case& c : cases) {
        auto bytes = good;
        c.damage(bytes);
        if (c.resealIt) reseal(bytes);
        writeAll(path, bytes);
        try {
            OctreeVolume::load(path);
            ADD_FAILURE() << c.name << ": loaded";
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
            EXPECT_NE(msg.find("t.mxo"), std::string::npos) << msg;
            EXPECT_NE(msg.find("byte "), std::string::npos) << msg;
        }
    }
}

TEST(OctreeFile, NonMinimalTreesAreRejected)
{
    // Hand-made buffer: a depth-1 root whose eight voxels share one colour
    // (it should have been a leaf root).
    test::TempDir dir;
    OctreeVolume tree(cube(2), Transform());
    for (int i = 0; i < 7; ++i) tree.setVoxel(Coord(i & 1, (i >> 1) & 1, (i >> 2) & 1), Rgba8(5, 5, 5, 255));
    tree.setVoxel(Coord(1, 1, 1), Rgba8(6, 5, 5, 255));
    tree.save(dir.file("m.mxo"));
    auto bytes = readAll(dir.file("m.mxo"));
    // Make the odd voxel's colour match the others, then reseal.
    const uint32_t odd = Rgba8(6, 5, 5, 255).packed(), same = Rgba8(5, 5, 5, 255).packed();
    bool patched = false;
    for (size_t i = 80 + sizeof(OctreeHeader); i + 4 <= bytes.size(); i += 4) {
        uint32_t v;
        std::memcpy(&v, bytes.data() + i, 4);
        if (v == odd) {
            std::memcpy(bytes.data() + i, &same, 4);
            patched = true;
        }
    }
    ASSERT_TRUE(patched);
    reseal(bytes);
    writeAll(dir.file("m.mxo"), bytes);
    try {
        OctreeVolume::load(dir.file("m.mxo"));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("not minimal"), std::string::npos) << e.what();
    }
}
