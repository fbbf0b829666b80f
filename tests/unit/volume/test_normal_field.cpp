// test_normal_field.cpp — stored normals: lookup, walk, file section, refusals.
#include "test_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/views/normal_view.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/volume/normal_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <tuple>

using namespace vdbvox;

namespace {

std::map<Coord, uint16_t> randomNormals(std::vector<NormalRecord>& records, int count, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> pos(-300, 300);
    std::uniform_int_distribution<int> code(0, 65535);
    std::map<Coord, uint16_t> truth;
    for (int i = 0; i < count; ++i) {
        const Coord c(pos(rng), pos(rng) / 8, pos(rng)); // clustered in y: bricks hold several
        const uint16_t k = uint16_t(code(rng));
        records.push_back({c, k});
        truth[c] = k; // a later record wins
    }
    return truth;
}

std::vector<uint8_t> sectionOf(const NormalField& field)
{
    std::vector<uint8_t> bytes;
    appendNormalSection(bytes, field);
    return bytes;
}

/// The field a section's bytes hold, read back from a file (throws as the
/// reader does).
std::shared_ptr<const NormalField> readSection(const std::vector<uint8_t>& bytes)
{
    test::TempDir dir;
    const std::string path = dir.file("s.bin");
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    BinaryReader in(path);
    return readNormalSection(in);
}

std::string readSectionError(const std::vector<uint8_t>& bytes)
{
    try {
        readSection(bytes);
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

} // namespace

TEST(NormalField, LooksUpEveryStoredVoxelAndNothingElse)
{
    std::vector<NormalRecord> records;
    const auto truth = randomNormals(records, 20000, 3);
    const auto field = NormalField::build(records);
    EXPECT_EQ(field->count(), truth.size());
    for (const auto& [c, k] : truth) {
        uint16_t got = 0;
        ASSERT_TRUE(field->code(c, got)) << c.x << "," << c.y << "," << c.z;
        EXPECT_EQ(got, k);
    }
    uint16_t unused;
    int misses = 0;
    for (int x = -310; x < 310; x += 7)
        for (int z = -310; z < 310; z += 5) {
            const Coord c(x, 1000, z); // far outside every stored brick row
            misses += field->code(c, unused) ? 0 : 1;
            if (!truth.count(Coord(x, 3, z))) {
                EXPECT_FALSE(field->code(Coord(x, 3, z), unused));
            }
        }
    EXPECT_GT(misses, 0);
    // The walk gives each once, and the empty field holds nothing.
    std::map<Coord, uint16_t> walked;
    field->forEach([&](const NormalRecord& r) { EXPECT_TRUE(walked.emplace(r.coord, r.code).second); });
    EXPECT_EQ(walked, truth);
    const auto empty = NormalField::build({});
    EXPECT_EQ(empty->count(), 0u);
    EXPECT_FALSE(empty->view().enabled());
    EXPECT_FALSE(empty->code(Coord(0, 0, 0), unused));
}

// A surface's bricks sit in rows along every axis; the lookup's linear
// probes stay short only if the slot hash mixes all three brick coordinates.
// (The multiplicative hash of before ignored x: this shell's lookups read
// 5.2 slots on average, 57 at worst.)
TEST(NormalField, ProbeChainsOfASurfaceStayShort)
{
    std::vector<NormalRecord> records;
    const double r = 220.0;
    for (int z = -230; z <= 230; ++z)
        for (int y = -230; y <= 230; ++y)
            for (int x = -230; x <= 230; x += 3) { // every third voxel: bricks as a surface's, fewer records
                const double d = std::sqrt(double(x) * x + double(y) * y + double(z) * z) - r;
                if (std::abs(d) < 1.0)
                    records.push_back({Coord(x, y, z), encodeOctahedral(Vec3(float(x), float(y), float(z)))});
            }
    const auto field = NormalField::build(records);
    const NormalView& v = field->view();
    ASSERT_GT(v.brickCount, 5000u);
    const auto* keys = reinterpret_cast<const uint64_t*>(v.data);
    uint64_t total = 0, longest = 0;
    for (uint64_t s = 0; s < v.slots; ++s) {
        if (keys[s] == kEmptyNormalKey) continue;
        const uint64_t home = normalSlotOf(keys[s], v.slots - 1);
        const uint64_t probes = ((s - home) & (v.slots - 1)) + 1; // slots read to find it
        total += probes;
        longest = std::max(longest, probes);
    }
    const double mean = double(total) / double(v.brickCount);
    // A table at most half full under a uniform hash: 1.5 probes expected.
    EXPECT_LT(mean, 2.0) << "longest " << longest;
    EXPECT_LT(longest, 64u);
}

// The build sorts by a compact key (the bricks' offsets and the bit) when it
// fits 64 bits and by the full brick key otherwise (a field spanning more
// than 2^18 bricks a side): both give the same field, duplicates resolved
// for the later record.
TEST(NormalField, NarrowAndWideFieldsSortAlike)
{
    const std::vector<Coord> spots = {Coord(5, -3, 9), Coord(-1, 0, 2), Coord(5, -3, 9),
                                      Coord(7, 7, 7),  Coord(-9, 4, 0), Coord(0, 0, 1)};
    for (const int32_t far : {0, (int32_t(1) << 23) - 8}) {
        std::vector<NormalRecord> records;
        for (size_t i = 0; i < spots.size(); ++i)
            records.push_back({spots[i], encodeOctahedral(Vec3(float(i) + 1.0f, 1.0f, 0.5f))});
        if (far != 0) { // two voxels near the ends of the index range widen the key past 64 bits
            records.push_back({Coord(-far, 0, 0), encodeOctahedral(Vec3(0, 1, 0))});
            records.push_back({Coord(far, far, far), encodeOctahedral(Vec3(0, 0, 1))});
        }
        const auto field = NormalField::build(records);
        EXPECT_EQ(field->count(), spots.size() - 1 + (far != 0 ? 2 : 0)) << "far " << far;
        uint16_t code = 0;
        ASSERT_TRUE(field->code(Coord(5, -3, 9), code));
        EXPECT_EQ(code, encodeOctahedral(Vec3(3.0f, 1.0f, 0.5f))) << "the later of two records wins";
        const std::vector<NormalRecord> got = field->records();
        for (size_t i = 1; i < got.size(); ++i) {
            const Coord a = got[i - 1].coord, b = got[i].coord;
            const auto brick = [](const Coord& c) { return std::tuple(c.x >> 3, c.y >> 3, c.z >> 3); };
            const auto bit = [](const Coord& c) { return (c.x & 7) + 8 * (c.y & 7) + 64 * (c.z & 7); };
            EXPECT_TRUE(brick(a) < brick(b) || (brick(a) == brick(b) && bit(a) < bit(b))) << "far " << far;
        }
    }
}

TEST(NormalField, FileSectionRoundTripsAndDamageIsRefused)
{
    std::vector<NormalRecord> records;
    randomNormals(records, 3000, 11);
    const auto field = NormalField::build(records);
    const std::vector<uint8_t> bytes = sectionOf(*field);
    const auto back = readSection(bytes);
    const auto a = field->records(), b = back->records();
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].coord, b[i].coord);
        EXPECT_EQ(a[i].code, b[i].code);
    }

    std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 5);
    EXPECT_NE(readSectionError(cut).find("normal section announces"), std::string::npos) << readSectionError(cut);
    std::vector<uint8_t> flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x40;
    EXPECT_NE(readSectionError(flipped).find("checksum mismatch"), std::string::npos);
    std::vector<uint8_t> tag = bytes;
    tag[0] = 'Q';
    EXPECT_NE(readSectionError(tag).find("tag VXNORMAL"), std::string::npos);
}

TEST(NormalField, FilteredKeepsWhatThePredicateKeeps)
{
    std::vector<NormalRecord> records;
    const auto truth = randomNormals(records, 2000, 5);
    const auto kept = NormalField::build(records)->filtered([](const Coord& c) { return c.x >= 0; });
    size_t expected = 0;
    for (const auto& [c, k] : truth) {
        uint16_t got;
        const bool has = kept->code(c, got);
        EXPECT_EQ(has, c.x >= 0);
        expected += c.x >= 0 ? 1 : 0;
    }
    EXPECT_EQ(kept->count(), expected);
}

namespace {

double degreesBetween(const Vec3& a, const DVec3& b)
{
    const double c = glm::dot(DVec3(a), b) / (glm::length(DVec3(a)) * glm::length(b));
    return std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / kPi;
}

} // namespace

// Issue 22's check: a sphere's stored normals agree with the analytic normal
// within the encoding's error (the implicit gradient is exact up to the
// central difference's O(h^2), far below it).
TEST(StoredNormals, ProceduralSphereMatchesTheAnalyticNormal)
{
    DenseVolume v(CoordBBox::fromDim(96, 96, 96), Transform(2.0 / 96, DVec3(-1.0)));
    const auto leaf = makeLeaf(makeShape("sphere", parseShapeParams("radius=0.7")), Colouring());
    generateInto(v, *leaf);
    ASSERT_GT(storeSceneNormals(v, *leaf), 5000u);
    double worst = 0.0;
    v.normals()->forEach([&](const NormalRecord& r) {
        worst = std::max(worst, degreesBetween(decodeOctahedral(r.code), v.transform().voxelCenter(r.coord)));
        EXPECT_FALSE(v.getVoxel(r.coord).isEmpty());
    });
    EXPECT_LE(worst, kOctahedralMaxErrorDegrees + 0.01);
}

// A mesh's: each surface voxel's normal is the area-weighted normal of the
// triangles that set it, so on a fine polygon sphere it stays within the
// facets' own deviation from the radius (a 64 x 128 sphere: ~3 degrees).
TEST(StoredNormals, MeshSphereNormalsFollowTheTriangles)
{
    const Mesh sphere = test::uvSphere(DVec3(0.0), 0.7, 64, 128);
    const GridPlacement grid = placeGrid(sphere, 96);
    std::vector<NormalRecord> normals;
    const VoxelRecords voxels = voxelizeSurface(sphere, grid, nullptr, 2, SurfaceMode::Conservative, &normals);
    ASSERT_EQ(normals.size(), voxels.size()) << "every surface voxel of a closed sphere gets a normal";
    double worst = 0.0;
    for (const NormalRecord& n : normals)
        worst = std::max(worst, degreesBetween(decodeOctahedral(n.code), grid.xform.voxelCenter(n.coord)));
    EXPECT_LT(worst, 5.0);
    // The same voxels, whatever the thread count.
    std::vector<NormalRecord> again;
    voxelizeSurface(sphere, grid, nullptr, 1, SurfaceMode::Conservative, &again);
    ASSERT_EQ(again.size(), normals.size());
    for (size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].code, normals[i].code);
}

// Contours (views/normal_view.h) travel beside the codes: a field with any
// narrower than the cube keeps them through its file section (tag VXNORMCT)
// and lookups; one without stays in the older section (VXNORMAL), and
// withoutContours() drops them.
TEST(NormalField, ContoursTravelWithTheirNormals)
{
    std::vector<NormalRecord> records;
    randomNormals(records, 2000, 5);
    std::mt19937 rng(9);
    for (NormalRecord& r : records) {
        const uint32_t lo = rng() % 200;
        r.contour = uint16_t(lo | ((lo + 1 + rng() % 50) << 8));
    }
    records[0].contour = kNoContour; // mixed: some voxels have none
    const auto field = NormalField::build(records);
    ASSERT_TRUE(field->hasContours());
    EXPECT_EQ(field->view().entryBytes, 4u);
    std::map<Coord, uint32_t> truth;
    for (const NormalRecord& r : records) truth[r.coord] = uint32_t(r.code) | (uint32_t(r.contour) << 16);
    for (const auto& [c, e] : truth) {
        uint32_t got = 0;
        ASSERT_TRUE(field->view().entry(c, got));
        EXPECT_EQ(got, e);
    }
    const std::vector<uint8_t> bytes = sectionOf(*field);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "VXNORMCT");
    const auto back = readSection(bytes);
    const auto a = field->records(), b = back->records();
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].coord, b[i].coord);
        EXPECT_EQ(a[i].code, b[i].code);
        EXPECT_EQ(a[i].contour, b[i].contour);
    }
    // Cut inside the contours: refused with the count, not read past the end.
    std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 3);
    EXPECT_NE(readSectionError(cut).find("normal section announces"), std::string::npos) << readSectionError(cut);

    const auto plain = field->withoutContours();
    EXPECT_FALSE(plain->hasContours());
    EXPECT_EQ(plain->view().entryBytes, 2u);
    EXPECT_EQ(plain->count(), field->count());
    const std::vector<uint8_t> old = sectionOf(*plain);
    EXPECT_EQ(std::string(old.begin(), old.begin() + 8), "VXNORMAL");
    EXPECT_LT(old.size(), bytes.size());
    for (const NormalRecord& r : plain->records()) EXPECT_EQ(r.contour, kNoContour);
}

// The voxelizer's contours are conservative: every point of every triangle
// lies inside the slab of the voxel that holds it (a ray meeting the surface
// is never culled), and they are tight: on a fine sphere the mean slab is a
// small part of the cube (so rays that only graze a voxel pass it).
TEST(StoredNormals, MeshContoursHoldTheirTrianglesAndLittleElse)
{
    const Mesh sphere = test::uvSphere(DVec3(0.0), 0.7, 48, 96);
    const GridPlacement grid = placeGrid(sphere, 64);
    std::vector<NormalRecord> normals;
    voxelizeSurface(sphere, grid, nullptr, 2, SurfaceMode::Conservative, &normals);
    const auto field = NormalField::build(normals);
    ASSERT_TRUE(field->hasContours());
    double width = 0.0;
    for (const NormalRecord& r : normals) width += double((r.contour >> 8) - (r.contour & 0xFF)) / 255.0;
    width /= double(normals.size());
    RecordProperty("mean_contour_width", std::to_string(width));
    EXPECT_LT(width, 0.3) << "slabs as wide as the cube cull nothing";

    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t checked = 0;
    for (size_t t = 0; t < sphere.triangles.size(); ++t)
        for (int k = 0; k < 8; ++k) {
            double a = u(rng), b = u(rng);
            if (a + b > 1.0) {
                a = 1.0 - a;
                b = 1.0 - b;
            }
            const auto& tri = sphere.triangles[t];
            const DVec3 p0 = grid.xform.worldToIndex(sphere.positions[tri[0]]);
            const DVec3 p1 = grid.xform.worldToIndex(sphere.positions[tri[1]]);
            const DVec3 p2 = grid.xform.worldToIndex(sphere.positions[tri[2]]);
            const DVec3 p = p0 + a * (p1 - p0) + b * (p2 - p0);
            const Coord c(int32_t(std::floor(p.x)), int32_t(std::floor(p.y)), int32_t(std::floor(p.z)));
            uint32_t e = 0;
            ASSERT_TRUE(field->view().entry(c, e)) << "a surface point's voxel has a normal";
            float lo, hi;
            decodeContour(uint16_t(e >> 16), lo, hi);
            const Vec3 m = octahedronPoint(uint16_t(e & 0xFFFF));
            const float d = glm::dot(m, Vec3(p - DVec3(c.x + 0.5, c.y + 0.5, c.z + 0.5)));
            ASSERT_GE(d, lo) << "triangle " << t;
            ASSERT_LE(d, hi) << "triangle " << t;
            ++checked;
        }
    EXPECT_GT(checked, 30000u);
}
