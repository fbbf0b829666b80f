// test_octree.cpp — the MX octree: minimality, edits against a dense
// reference, insert/truncate semantics and the traversal against the dense DDA.
#include "test_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"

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

} // namespace

TEST(Octree, DepthIsTheSmallestCoveringPowerOfTwo)
{
    EXPECT_EQ(OctreeVolume(cube(48), Transform()).depth(), 6);
    EXPECT_EQ(OctreeVolume(cube(64), Transform()).depth(), 6);
    EXPECT_EQ(OctreeVolume(CoordBBox::fromDim(3, 70, 1), Transform()).depth(), 7);
    EXPECT_EQ(OctreeVolume(cube(48), Transform()).extent(), cube(48)) << "the cube is the structure's, not the extent";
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
    s.camera = autoFrameCamera(dense.worldBounds(), 96, 64, 45.0);
    s.lights = {autoLight(dense.worldBounds(), s.camera)};
    s.shadows = true;
    for (RenderMode mode : {RenderMode::First, RenderMode::Accumulate}) {
        s.mode = mode;
        const RenderResult a = CpuRenderer().render(dense.view(), dense.transform(), s),
                           b = CpuRenderer().render(tree.view(), tree.transform(), s);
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
