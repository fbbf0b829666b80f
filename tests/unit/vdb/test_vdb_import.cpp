// test_vdb_import.cpp — foreign .vdb files from ../shared/data/vdb: fog, level
// sets, grid selection, point data and damaged input.
#include "test_util.h"
#include "unit/vdb/vdb_fixtures.h"

#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/vdb/vdb_volume.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/volume/normal_field.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

using namespace vdbvox;

namespace {

std::string loadError(const std::string& path, const VdbImportOptions& options = {})
{
    try {
        VdbVolume::load(path, options);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << path << " loaded";
    return {};
}

} // namespace

TEST(VdbImport, EveryFileInSharedDataLoadsOrIsRefusedClearly)
{
    REQUIRE_SHARED(dir, "vdb");
    int loaded = 0, refused = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".vdb") continue;
        try {
            const auto v = VdbVolume::load(entry.path().string());
            EXPECT_GT(v->activeVoxelCount(), 0u) << entry.path();
            ++loaded;
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(entry.path().filename().string()), std::string::npos) << msg;
            EXPECT_NE(msg.find("point data"), std::string::npos) << "only point grids are refused: " << msg;
            ++refused;
        }
    }
    EXPECT_GE(loaded, 5);
    EXPECT_GE(refused, 2);
}

// Every voxel with any density stays a voxel, and the range is kept: with
// densities above 1 the scale is 1 / the largest (reported), so the alphas
// spread over 1..255 instead of clamping to a flat 255.
TEST(VdbImport, FogKeepsEveryVoxelAndItsDensityRange)
{
    REQUIRE_SHARED(path, "vdb/cortex_smoke.vdb");
    const auto v = VdbVolume::load(path);
    EXPECT_EQ(v->activeVoxelCount(), 1049275u) << "vdb_print: 1,049,275 active voxels, all with density > 0";
    const std::string note = std::get<std::string>(*v->statistics().find("import"));
    EXPECT_NE(note.find("1 / the largest density"), std::string::npos) << note;
    EXPECT_NE(note.find("5.71"), std::string::npos) << note;
    uint32_t lo = 255, hi = 0;
    std::vector<uint64_t> histogram(256, 0);
    v->forEachActive([&](const Coord&, Rgba8 c) {
        lo = std::min<uint32_t>(lo, c.a());
        hi = std::max<uint32_t>(hi, c.a());
        ++histogram[c.a()];
    });
    EXPECT_EQ(lo, 1u);
    EXPECT_EQ(hi, 255u);
    EXPECT_LT(histogram[255], v->activeVoxelCount() / 100) << "the densest voxels only, not a saturated block";
    // --density-scale chooses it instead: 1 clamps (the old behaviour, but
    // still no voxel lost).
    VdbImportOptions clamp;
    clamp.densityScale = 1.0;
    const auto c = VdbVolume::load(path, clamp);
    EXPECT_EQ(c->activeVoxelCount(), 1049275u);
    EXPECT_NE(std::get<std::string>(*c->statistics().find("import")).find("--density-scale"), std::string::npos);
}

TEST(VdbImport, FogDensityBecomesAlpha)
{
    REQUIRE_SHARED(path, "vdb/arnoldusd_torus01.vdb");
    VdbImportOptions o;
    o.gridName = "voxel_fog_density";
    const auto v = VdbVolume::load(path, o);
    EXPECT_EQ(v->activeVoxelCount(), 2450u); // vdb_print: 2.45K voxels, densities 0.027..100
    const Statistics s = v->statistics();
    EXPECT_NE(std::get<std::string>(*s.find("import")).find("fog"), std::string::npos);
}

TEST(VdbImport, LevelSetSurfaceOrInterior)
{
    REQUIRE_SHARED(path, "vdb/cortex_sphere.vdb");
    const auto surface = VdbVolume::load(path);
    VdbImportOptions inside;
    inside.levelSetInterior = true;
    const auto interior = VdbVolume::load(path, inside);
    // A ball of radius ~62 voxels: the interior is far larger than its shell.
    EXPECT_GT(interior->activeVoxelCount(), 5 * surface->activeVoxelCount());
    const CoordBBox bs = surface->bounds(), bi = interior->bounds();
    // The surface band reaches one voxel beyond the zero crossing on each side
    // (plus rounding): its box exceeds the interior's by at most 2 per side.
    for (int a = 0; a < 3; ++a) {
        EXPECT_GE(bs.dim(a), bi.dim(a));
        EXPECT_LE(bs.dim(a), bi.dim(a) + 4);
    }
    // The centre is inside, not on the surface.
    const Coord c((bs.min.x + bs.max.x) / 2, (bs.min.y + bs.max.y) / 2, (bs.min.z + bs.max.z) / 2);
    EXPECT_TRUE(surface->getVoxel(c).isEmpty());
    EXPECT_FALSE(interior->getVoxel(c).isEmpty());
}

// Issue 22: an imported level set's stored normals are its SDF gradient.
// cortex_sphere.vdb is a sphere of radius ~62 voxels, so every band voxel's
// normal must point along the radius (within the encoding's 0.7 degrees and
// the file's own distance error near the surface); with the interior, only
// the band voxels inside carry one, so the interior's cells still merge.
TEST(VdbImport, LevelSetNormalsAreTheSdfGradient)
{
    REQUIRE_SHARED(path, "vdb/cortex_sphere.vdb");
    EXPECT_EQ(VdbVolume::load(path)->normals(), nullptr) << "normals are opt-in";
    VdbImportOptions o;
    o.levelSetNormals = true;
    const auto surface = VdbVolume::load(path, o);
    ASSERT_NE(surface->normals(), nullptr);
    EXPECT_EQ(surface->normals()->count(), surface->activeVoxelCount()) << "every band voxel has a gradient";
    const CoordBBox b = surface->bounds();
    const DVec3 centre = surface->transform().indexToWorld(
        DVec3((b.min.x + b.max.x + 1) * 0.5, (b.min.y + b.max.y + 1) * 0.5, (b.min.z + b.max.z + 1) * 0.5));
    double worst = 0.0;
    surface->normals()->forEach([&](const NormalRecord& r) {
        const Coord& c = r.coord;
        const uint16_t code = r.code;
        const DVec3 radial = glm::normalize(surface->transform().voxelCenter(c) - centre);
        const double cosine = std::clamp(glm::dot(DVec3(decodeOctahedral(code)), radial), -1.0, 1.0);
        worst = std::max(worst, std::acos(cosine) * 180.0 / kPi);
        EXPECT_FALSE(surface->getVoxel(c).isEmpty());
    });
    EXPECT_LT(worst, 3.0) << "a sphere's SDF gradient is radial";
    const std::string note = std::get<std::string>(*surface->statistics().find("import"));
    EXPECT_NE(note.find("stored normals from the SDF gradient"), std::string::npos) << note;

    o.levelSetInterior = true;
    const auto interior = VdbVolume::load(path, o);
    ASSERT_NE(interior->normals(), nullptr);
    EXPECT_GT(interior->normals()->count(), surface->normals()->count() / 4);
    EXPECT_LT(interior->normals()->count(), interior->activeVoxelCount() / 4) << "the depths carry none";
    interior->normals()->forEach([&](const NormalRecord& r) { EXPECT_FALSE(interior->getVoxel(r.coord).isEmpty()); });
}

TEST(VdbImport, FogVolumesRefuseStoredNormals)
{
    REQUIRE_SHARED(path, "vdb/cortex_smoke.vdb");
    VdbImportOptions o;
    o.levelSetNormals = true;
    const std::string msg = loadError(path, o);
    EXPECT_NE(msg.find("not a level set"), std::string::npos) << msg;
}

TEST(VdbImport, GridSelectionErrorsListTheGrids)
{
    REQUIRE_SHARED(path, "vdb/arnoldusd_grids.vdb");
    VdbImportOptions o;
    o.gridName = "temperature";
    const std::string msg = loadError(path, o);
    EXPECT_NE(msg.find("no grid named 'temperature'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("#2 'density'"), std::string::npos) << "several grids share a name: list them by index";
    o.gridName = "#2";
    EXPECT_GT(VdbVolume::load(path, o)->activeVoxelCount(), 500u); // the third grid: 803 voxels
    o.gridName = "#9";
    EXPECT_NE(loadError(path, o).find("no grid #9"), std::string::npos);
}

TEST(VdbImport, PointDataIsRefusedWithASentence)
{
    REQUIRE_SHARED(path, "vdb/cortex_points.vdb");
    const std::string msg = loadError(path);
    EXPECT_NE(msg.find("point data"), std::string::npos) << msg;
    // The file holds points only: --grid would not help, so it is not offered.
    EXPECT_EQ(msg.find("--grid"), std::string::npos) << msg;
    EXPECT_NE(msg.find("has no voxel grid"), std::string::npos) << msg;
}

TEST(VdbImport, DamagedFilesAreClearErrors)
{
    test::TempDir dir;
    test::sampleVdbVolume()->save(dir.file("t.vdb"));
    std::ifstream in(dir.file("t.vdb"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    {
        std::ofstream(dir.file("cut.vdb"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
        const std::string msg = loadError(dir.file("cut.vdb"));
        EXPECT_NE(msg.find("cut.vdb"), std::string::npos) << msg;
    }
    {
        std::ofstream(dir.file("text.vdb")) << "not a vdb";
        EXPECT_NE(loadError(dir.file("text.vdb")).find("not an OpenVDB file"), std::string::npos);
    }
    {
        std::string bad = bytes;
        for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64; ++i) bad[i] = char(0xff);
        std::ofstream(dir.file("bad.vdb"), std::ios::binary) << bad;
        try {
            VdbVolume::load(dir.file("bad.vdb"));
            // A flip inside compressed voxel data may still decode; then the
            // result must at least be a volume, never a crash.
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("bad.vdb"), std::string::npos) << e.what();
        }
    }
}
