// test_octree_file.cpp — the .mxo format: bit-exact round trips, damaged and
// non-minimal files refused with a reason.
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

#include <unistd.h> // truncate

#include <tbb/global_control.h>

using namespace vdbvox;

namespace {

CoordBBox cube(int n)
{
    return CoordBBox::fromDim(n, n, n);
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
/// The .mxo v2 header (docs/FORMATS.md): 104 bytes, the extent at 56..79,
/// the payload checksum at 88, the header checksum of bytes 0..95 at 96.
constexpr size_t kHeaderBytes = 104;

void reseal(std::vector<char>& bytes)
{
    const uint64_t payload = checksum64(bytes.data() + kHeaderBytes, bytes.size() - kHeaderBytes);
    std::memcpy(bytes.data() + 88, &payload, 8);
    const uint64_t header = checksum64(bytes.data(), 96);
    std::memcpy(bytes.data() + 96, &header, 8);
}

} // namespace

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
    ASSERT_GT(good.size(), kHeaderBytes + sizeof(OctreeHeader) + 64);
    const size_t payload = kHeaderBytes;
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
        {"extent not the cube's", [&](std::vector<char>& b) { putU32(b, 56, 7); }, true, "does not match"},
        {"extent smaller than the voxels", [&](std::vector<char>& b) { putU32(b, 68, 0); }, true, "outside"},
        {"extent empty", [&](std::vector<char>& b) { putU32(b, 72, uint32_t(-5)); }, true, "empty"},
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
    for (size_t i = kHeaderBytes + sizeof(OctreeHeader); i + 4 <= bytes.size(); i += 4) {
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

// The extent the user asked for survives the file; the octree's power-of-two
// cube stays inside the structure.
TEST(OctreeFile, TheExtentRoundTripsAndVersion1FilesStillRead)
{
    test::TempDir dir;
    OctreeVolume tree(CoordBBox::fromDim(40, 12, 25), Transform(0.5, DVec3(1.0, 2.0, 3.0)));
    tree.setVoxel(Coord(39, 11, 24), Rgba8(9, 8, 7, 255));
    EXPECT_THROW(tree.setVoxel(Coord(40, 0, 0), Rgba8(1, 1, 1, 255)), Error) << "inside the cube, outside the extent";
    const std::string path = dir.file("e.mxo");
    tree.save(path);
    const auto back = OctreeVolume::load(path);
    EXPECT_EQ(back->extent(), CoordBBox::fromDim(40, 12, 25));
    EXPECT_EQ(back->depth(), 6);
    EXPECT_EQ(back->getVoxel(Coord(39, 11, 24)), Rgba8(9, 8, 7, 255));

    // A version-1 file (no extent field): its extent is the cube.  Made from
    // the v2 bytes: drop the extent, mark version 1 and an 80-byte header,
    // and seal it again.
    std::vector<char> v2 = readAll(path), v1;
    v1.insert(v1.end(), v2.begin(), v2.begin() + 56);
    v1.insert(v1.end(), v2.begin() + 80, v2.end());
    const uint32_t version = 1, headerBytes = 80;
    std::memcpy(v1.data() + 8, &version, 4);
    std::memcpy(v1.data() + 16, &headerBytes, 4);
    const uint64_t header = checksum64(v1.data(), 72);
    std::memcpy(v1.data() + 72, &header, 8);
    writeAll(dir.file("v1.mxo"), v1);
    const auto old = OctreeVolume::load(dir.file("v1.mxo"));
    EXPECT_EQ(old->extent(), cube(64));
    EXPECT_EQ(old->activeVoxelCount(), 1u);
    EXPECT_EQ(old->getVoxel(Coord(39, 11, 24)), Rgba8(9, 8, 7, 255));
}

namespace {

/// A tree of scattered voxels whose .mxo spans many pages (a sphere's tree
/// merges into a few kilobytes).
std::unique_ptr<OctreeVolume> scatteredTree(int n, uint32_t seed)
{
    auto tree = std::make_unique<OctreeVolume>(cube(n), Transform(0.25, DVec3(0.0)));
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> at(0, n - 1);
    std::uniform_int_distribution<int> colour(1, 255);
    for (int i = 0; i < 60000; ++i)
        tree->setVoxel(Coord(at(rng), at(rng), at(rng)), Rgba8(uint8_t(colour(rng)), 7, 9, 255));
    return tree;
}

std::map<std::tuple<int, int, int>, uint32_t> voxelsOf(const Volume& v)
{
    std::map<std::tuple<int, int, int>, uint32_t> out;
    v.forEachActive([&](const Coord& c, Rgba8 value) { out[{c.x, c.y, c.z}] = value.packed(); });
    return out;
}

} // namespace

TEST(OctreeFile, MappedAndReadLoadsAreTheSameVolume)
{
    test::TempDir dir;
    const auto tree = scatteredTree(128, 5);
    tree->save(dir.file("s.mxo"));
    const auto mapped = OctreeVolume::load(dir.file("s.mxo"), MappedFile::Mode::Map);
    const auto read = OctreeVolume::load(dir.file("s.mxo"), MappedFile::Mode::Read);
    EXPECT_TRUE(mapped->isMapped()) << "a regular file on this platform maps";
    EXPECT_FALSE(read->isMapped());
    EXPECT_EQ(mapped->buffer(), tree->buffer());
    EXPECT_EQ(read->buffer(), tree->buffer());
    EXPECT_EQ(mapped->bounds(), tree->bounds());
    EXPECT_EQ(mapped->activeVoxelCount(), tree->activeVoxelCount());
    EXPECT_EQ(mapped->memoryBytes(), read->memoryBytes()) << "a mapped tree reports the structure's size";
    EXPECT_EQ(voxelsOf(*mapped), voxelsOf(*read));
    EXPECT_EQ(mapped->getVoxel(Coord(0, 0, 0)).packed(), tree->getVoxel(Coord(0, 0, 0)).packed());
}

TEST(OctreeFile, EditingAMappedTreeCopiesItAndLeavesTheFileAlone)
{
    test::TempDir dir;
    const auto tree = scatteredTree(64, 6);
    tree->save(dir.file("s.mxo"));
    const std::vector<char> before = readAll(dir.file("s.mxo"));
    const auto mapped = OctreeVolume::load(dir.file("s.mxo"));
    ASSERT_TRUE(mapped->isMapped());
    mapped->setVoxel(Coord(1, 2, 3), Rgba8(1, 2, 3, 255));
    EXPECT_EQ(mapped->getVoxel(Coord(1, 2, 3)).packed(), Rgba8(1, 2, 3, 255).packed());
    EXPECT_FALSE(mapped->isMapped()) << "the first edit moves the tree into owned memory";
    EXPECT_EQ(readAll(dir.file("s.mxo")), before) << "a mapping is never written through";
}

TEST(OctreeFile, DamagedFilesAreRefusedWhenMapped)
{
    test::TempDir dir;
    scatteredTree(64, 7)->save(dir.file("s.mxo"));
    std::vector<char> bytes = readAll(dir.file("s.mxo"));
    writeAll(dir.file("short.mxo"), std::vector<char>(bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() / 2)));
    bytes[bytes.size() / 2] ^= 0x10;
    writeAll(dir.file("flipped.mxo"), bytes);
    for (const char* name : {"short.mxo", "flipped.mxo"}) {
        try {
            OctreeVolume::load(dir.file(name), MappedFile::Mode::Map);
            ADD_FAILURE() << name << " loaded";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    }
}

TEST(OctreeFile, AFileShrunkUnderItsMappingReadsAsZerosInsteadOfCrashing)
{
    // Another program truncates the file after it was validated: the pages
    // past the new end would raise SIGBUS.  MappedFile's handler maps zero
    // pages over them; the traversal takes zeros for empty nodes.
    test::TempDir dir;
    const auto tree = scatteredTree(128, 8);
    tree->save(dir.file("s.mxo"));
    const auto mapped = OctreeVolume::load(dir.file("s.mxo"));
    ASSERT_TRUE(mapped->isMapped());
    EXPECT_NO_THROW(mapped->requireSourceIntact());
    const uint64_t voxels = mapped->activeVoxelCount();
    ASSERT_EQ(::truncate(dir.file("s.mxo").c_str(), 4096), 0);
    uint64_t seen = 0;
    mapped->forEachActive([&](const Coord&, Rgba8) { ++seen; });
    EXPECT_LT(seen, voxels) << "most of the tree's pages are gone";
    EXPECT_GT(mapped->pagesLostToTruncation(), 0u) << "the volume knows its file changed under it";
    (void)mapped->getVoxel(Coord(100, 100, 100)); // still no crash
    const std::vector<uint64_t> copy = mapped->buffer();
    EXPECT_EQ(copy.size(), tree->buffer().size());
    // And nothing is made from the zeros: the check throws, naming the cause,
    // and a save (which copies from the mapping) is refused before its commit.
    try {
        mapped->requireSourceIntact();
        ADD_FAILURE() << "a shrunk mapping passed";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("truncated by another program"), std::string::npos) << e.what();
    }
    EXPECT_THROW(mapped->save(dir.file("copy.mxo")), Error);
    EXPECT_FALSE(std::ifstream(dir.file("copy.mxo")).good()) << "no half-made copy is left";
}
