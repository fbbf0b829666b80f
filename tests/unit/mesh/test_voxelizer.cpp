// test_voxelizer.cpp — the conservative surface voxelizer against analytic
// counts, sampled surface points, textures, thread counts and binvox.
#include "test_util.h"

#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/mesh/closed_mesh.h"
#include "vdbvox/mesh/solid_voxelizer.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/volume/normal_field.h"

#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <fstream>
#include <random>
#include <set>
#include <tuple>

using namespace vdbvox;

namespace {

/// A unit quad in z = 0 with texture coordinates (0,0)..(1,1), material `tex`.
void writeTexturedQuad(const test::TempDir& dir, const std::string& mapKd)
{
    std::ofstream(dir.file("quad.mtl")) << "newmtl tex\nKd 0.2 0.4 0.6\n" << mapKd << "\n";
    std::ofstream(dir.file("quad.obj")) << "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                           "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl tex\nf 1/1 2/2 3/3 4/4\n";
}
} // namespace

// map_Kd: each surface voxel takes the texel at its nearest surface point.
// A 4x4 texture of four 2x2 blocks (the file's top row is v = 1).
TEST(Voxelizer, TextureColoursFollowTheUvs)
{
    test::TempDir dir;
    Image tex(4, 4);
    const Vec4 red(1, 0, 0, 1), green(0, 1, 0, 1), blue(0, 0, 1, 1), white(1, 1, 1, 1);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) tex.at(x, y) = y < 2 ? (x < 2 ? red : green) : (x < 2 ? blue : white);
    tex.write(dir.file("checker.png"));
    writeTexturedQuad(dir, "map_Kd -s 1 1 1 checker.png");
    const Mesh m = loadMesh(dir.file("quad.obj"));
    EXPECT_TRUE(m.warnings.empty());
    ASSERT_EQ(m.triangleTexcoords.size(), 2u);
    ASSERT_TRUE(m.materials.at(0).texture);
    const GridPlacement grid = placeGrid(m, 32, 0.0, 0);
    std::map<std::pair<int, int>, Rgba8> byXY;
    for (const VoxelRecord& r : voxelizeSurface(m, grid)) byXY[{r.coord.x, r.coord.y}] = r.value;
    // Voxel columns near each block's centre (u, v = 0.25 / 0.75 of 32 voxels).
    EXPECT_EQ(byXY.at({8, 8}), Rgba8(0, 0, 255, 255)) << "bottom-left: the file's bottom rows";
    EXPECT_EQ(byXY.at({24, 8}), Rgba8(255, 255, 255, 255));
    EXPECT_EQ(byXY.at({8, 24}), Rgba8(255, 0, 0, 255)) << "top-left: the file's first rows";
    EXPECT_EQ(byXY.at({24, 24}), Rgba8(0, 255, 0, 255));
}

TEST(Voxelizer, MissingTextureWarnsAndKeepsKd)
{
    test::TempDir dir;
    writeTexturedQuad(dir, "map_Kd missing.png");
    const Mesh m = loadMesh(dir.file("quad.obj"));
    ASSERT_EQ(m.warnings.size(), 1u);
    EXPECT_NE(m.warnings[0].find("quad.mtl:3: texture 'missing.png' cannot be used"), std::string::npos)
        << m.warnings[0];
    EXPECT_NE(m.warnings[0].find("keeps its Kd colour"), std::string::npos);
    const GridPlacement grid = placeGrid(m, 16, 0.0, 0);
    for (const VoxelRecord& r : voxelizeSurface(m, grid)) ASSERT_EQ(r.value, Rgba8::fromFloat(0.2f, 0.4f, 0.6f, 1.0f));
}

// A box whose faces lie on half-integers of the index grid touches exactly the
// shell of voxels 2..12 on each axis: 11^3 - 9^3 voxels.
TEST(Voxelizer, BoxSurfaceMatchesTheShellCount)
{
    test::TempDir dir;
    test::writeBoxObj(dir.file("box.obj"), DVec3(2.5), DVec3(12.5));
    const Mesh m = loadMesh(dir.file("box.obj"));
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(16, 16, 16);
    VoxelizeStats stats;
    const auto voxels = voxelizeSurface(m, g, &stats, 2);
    EXPECT_EQ(voxels.size(), size_t(11 * 11 * 11 - 9 * 9 * 9));
    for (const auto& v : voxels) {
        const bool onShell =
            v.coord.x == 2 || v.coord.x == 12 || v.coord.y == 2 || v.coord.y == 12 || v.coord.z == 2 || v.coord.z == 12;
        ASSERT_TRUE(onShell) << v.coord.x << "," << v.coord.y << "," << v.coord.z;
        ASSERT_EQ(v.value, kDefaultMeshColour);
    }
    EXPECT_EQ(stats.triangles, 12u);
}

// A face exactly on voxel boundaries touches the closed cubes on both sides.
TEST(Voxelizer, ClosedCubesOnBoundaries)
{
    test::TempDir dir;
    test::writeBoxObj(dir.file("box.obj"), DVec3(2.0), DVec3(6.0));
    GridPlacement g;
    g.xform = Transform(1.0, DVec3(0.0));
    g.extent = CoordBBox::fromDim(10, 10, 10);
    const auto voxels = voxelizeSurface(loadMesh(dir.file("box.obj")), g, nullptr, 1);
    // Faces at 2 and 6 touch voxels 1..6 on each axis: a shell two voxels thick.
    EXPECT_EQ(voxels.size(), size_t(6 * 6 * 6 - 2 * 2 * 2));
}

TEST(Voxelizer, NoSampledSurfacePointIsMissedOnTheBunny)
{
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh m = loadMesh(bunny);
    const GridPlacement g = placeGrid(m, 128);
    const auto voxels = voxelizeSurface(m, g, nullptr, 2);
    std::set<std::tuple<int, int, int>> have;
    for (const auto& v : voxels) have.insert({v.coord.x, v.coord.y, v.coord.z});
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t missing = 0, samples = 0;
    for (size_t t = 0; t < m.triangles.size(); t += 3) {
        const auto& tri = m.triangles[t];
        for (int s = 0; s < 8; ++s) {
            double a = u(rng), b = u(rng);
            if (a + b > 1.0) {
                a = 1.0 - a;
                b = 1.0 - b;
            }
            const DVec3 p = m.positions[tri[0]] * (1.0 - a - b) + m.positions[tri[1]] * a + m.positions[tri[2]] * b;
            const DVec3 i = g.xform.worldToIndex(p);
            ++samples;
            if (!have.count({int(std::floor(i.x)), int(std::floor(i.y)), int(std::floor(i.z))})) ++missing;
        }
    }
    EXPECT_EQ(missing, 0u) << "of " << samples << " samples";
    EXPECT_GT(voxels.size(), 40000u);
}

TEST(Voxelizer, ThreadCountDoesNotChangeTheVoxels)
{
    REQUIRE_SHARED(bunny, "meshes/stanford/bunny/bun_zipper.ply");
    const Mesh m = loadMesh(bunny);
    const GridPlacement g = placeGrid(m, 96);
    const auto one = voxelizeSurface(m, g, nullptr, 1), two = voxelizeSurface(m, g, nullptr, 2);
    ASSERT_EQ(one.size(), two.size());
    for (size_t i = 0; i < one.size(); ++i) {
        ASSERT_EQ(one[i].coord, two[i].coord);
        ASSERT_EQ(one[i].value, two[i].value);
    }
}

TEST(Voxelizer, PlacementPadsAndCentres)
{
    test::TempDir dir;
    test::writeBoxObj(dir.file("box.obj"), DVec3(-1, 0, 0), DVec3(3, 1, 2));
    const Mesh m = loadMesh(dir.file("box.obj"));
    // 40 voxels along x, the 2 padding voxels on each side included: the
    // 4-unit box spans the 36 inside (a hair less: 1/1024 voxel clearance).
    // The 1- and 2-unit axes are 9 and 18 voxels long plus the clearance on
    // both sides, so they take 10 and 19 voxels, plus padding.
    const GridPlacement g = placeGrid(m, 40, 0.0, 2);
    EXPECT_NEAR(g.xform.voxelSize(), 4.0 / 36.0, 1e-4);
    EXPECT_EQ(g.extent.dim(0), 40);
    EXPECT_EQ(g.extent.dim(1), 10 + 4);
    EXPECT_EQ(g.extent.dim(2), 19 + 4);
    EXPECT_NEAR(g.xform.origin().x, 1.0 - 20.0 * g.xform.voxelSize(), 1e-9) << "centred";
    // By voxel size the padding is added around, and a mesh exactly 40
    // voxels long gets a 41st for the clearance: 41 + 4.
    const GridPlacement bySize = placeGrid(m, 0, 0.1, 2);
    EXPECT_EQ(bySize.extent.dim(0), 45);
    EXPECT_THROW(placeGrid(m, 0), Error);
    EXPECT_THROW(placeGrid(m, 4, 0.0, 2), Error) << "no room inside the padding";
    EXPECT_THROW(placeGrid(m, 10, 1e-9), Error) << "absurd grid sizes are refused";
}

// --res N means N voxels, and the padding stays empty: the box's voxels run
// from `padding` to extent - 1 - padding on every axis where it is longest,
// also when its faces fall exactly on voxel boundaries.
TEST(Voxelizer, ResolutionIncludesThePaddingWhichStaysEmpty)
{
    test::TempDir dir;
    test::writeBoxObj(dir.file("box.obj"), DVec3(0.0), DVec3(1.0)); // a cube: every axis is the longest
    const Mesh m = loadMesh(dir.file("box.obj"));
    for (const int res : {8, 32, 64})
        for (const int padding : {0, 1, 3}) {
            const GridPlacement g = placeGrid(m, res, 0.0, padding);
            ASSERT_EQ(g.extent, CoordBBox::fromDim(res, res, res)) << res << " pad " << padding;
            for (const SurfaceMode mode : {SurfaceMode::Conservative, SurfaceMode::Thin}) {
                CoordBBox b;
                for (const VoxelRecord& r : voxelizeSurface(m, g, nullptr, 2, mode)) b.expand(r.coord);
                EXPECT_EQ(b, CoordBBox(Coord(padding, padding, padding),
                                       Coord(res - 1 - padding, res - 1 - padding, res - 1 - padding)))
                    << res << " pad " << padding;
            }
        }
}

TEST(Voxelizer, EveryThingi10kMeshConvertsOrFailsClearly)
{
    REQUIRE_SHARED(root, "meshes/thingi10k");
    size_t converted = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
        if (!entry.is_regular_file() || !isMeshFile(entry.path().string())) continue;
        try {
            const Mesh m = loadMesh(entry.path().string());
            const auto voxels = voxelizeSurface(m, placeGrid(m, 32), nullptr, 2);
            EXPECT_GT(voxels.size(), 0u) << entry.path();
            ++converted;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(entry.path().filename().string()), std::string::npos) << e.what();
        }
    }
    EXPECT_GT(converted, 20u);
}

// chair_model.binvox was made by binvox from chair_model.obj.  Voxelizing the
// same mesh on the grid that file declares, both are surface voxelizations
// that can only disagree on voxels the surface barely touches; a placement
// error of even one voxel would drop the IoU of a one-voxel-thin surface far
// below 0.5.  Measured: 0.984, with every one of our voxels also in binvox's.
TEST(Voxelizer, AgreesWithBinvoxOnTheTrimeshChair)
{
    REQUIRE_SHARED(mesh, "meshes/classic/trimesh/chair_model.obj");
    REQUIRE_SHARED(grid, "binvox/trimesh_chair_model.binvox");
    const auto reference = BackendRegistry::global().open(grid);
    GridPlacement g;
    g.xform = reference->transform();
    g.extent = CoordBBox::fromDim(32, 32, 32);
    const auto ours = voxelizeSurface(loadMesh(mesh), g, nullptr, 2);
    size_t both = 0;
    for (const auto& v : ours) both += reference->getVoxel(v.coord).isEmpty() ? 0 : 1;
    const double iou = double(both) / double(ours.size() + reference->activeVoxelCount() - both);
    EXPECT_GE(iou, 0.95) << "IoU " << iou;
}

namespace {

/// Two overlapping spheres, the second wound inward: a model that every slab
/// and chunk size of the streaming tests cuts somewhere.
Mesh twoSpheres()
{
    Mesh m = test::uvSphere(DVec3(-0.3, 0.0, 0.0), 0.45, 24, 48);
    const Mesh other = test::uvSphere(DVec3(0.4, 0.1, 0.05), 0.3, 16, 32, /*inward=*/true);
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), other.positions.begin(), other.positions.end());
    for (const auto& t : other.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    return m;
}

} // namespace

TEST(Voxelizer, StreamedSlabsGiveTheSameVolumeInEveryBackend)
{
    // The slabs cut through the model, and through a voxel's neighbourhood,
    // for every slab size below.
    const Mesh m = twoSpheres();
    const GridPlacement grid = placeGrid(m, 56);
    std::vector<NormalRecord> oneNormals;
    const VoxelRecords one = voxelizeSurface(m, grid, nullptr, 2, SurfaceMode::Conservative, &oneNormals);
    ASSERT_GT(one.size(), 1000u);
    for (const char* backend : {"dense", "octree", "vdb"}) {
        auto reference = BackendRegistry::global().require(backend).create(grid.extent, grid.xform);
        reference->insertBatch(one.data(), one.size());
        std::vector<std::tuple<int, int, int, uint32_t>> want;
        reference->forEachActive([&](const Coord& c, Rgba8 v) { want.emplace_back(c.x, c.y, c.z, v.packed()); });
        std::sort(want.begin(), want.end());
        // Slabs of ~1, ~7 and ~30 voxels along x, and one slab for the whole grid.
        for (uint64_t slabVoxels : {uint64_t(1), uint64_t(800), uint64_t(3000), uint64_t(1) << 30}) {
            auto streamed = BackendRegistry::global().require(backend).create(grid.extent, grid.xform);
            std::vector<NormalRecord> normals;
            VoxelizeStats stats;
            const uint64_t n =
                voxelizeSurfaceInto(*streamed, m, grid, &stats, 2, SurfaceMode::Conservative, &normals, slabVoxels);
            EXPECT_EQ(n, one.size()) << backend << " slabs of " << slabVoxels;
            EXPECT_EQ(stats.voxels, one.size());
            std::vector<std::tuple<int, int, int, uint32_t>> got;
            streamed->forEachActive([&](const Coord& c, Rgba8 v) { got.emplace_back(c.x, c.y, c.z, v.packed()); });
            std::sort(got.begin(), got.end());
            EXPECT_EQ(got, want) << backend << " slabs of " << slabVoxels;
            ASSERT_EQ(normals.size(), oneNormals.size());
            for (size_t i = 0; i < normals.size(); ++i) {
                ASSERT_EQ(normals[i].coord, oneNormals[i].coord) << i;
                ASSERT_EQ(normals[i].code, oneNormals[i].code) << i;
            }
        }
    }
}

TEST(Voxelizer, OctreeBuiltChunkByChunkIsTheOnePassTree)
{
    // Chunk cubes of 4, 8 and 16 voxels cut the model everywhere; the last
    // level is the whole 64^3 cube.  The layout is canonical, so the buffers
    // must be equal byte for byte.
    const Mesh m = twoSpheres();
    const GridPlacement grid = placeGrid(m, 56);
    std::vector<NormalRecord> oneNormals;
    const VoxelRecords one = voxelizeSurface(m, grid, nullptr, 2, SurfaceMode::Conservative, &oneNormals);
    const std::vector<NormalRecord> wantNormals = NormalField::build(oneNormals)->records();
    OctreeVolume reference(grid.extent, grid.xform);
    reference.insertBatch(one.data(), one.size());
    for (int level : {2, 3, 4, 6}) {
        const SurfaceChunks chunks(m, grid, int64_t(1) << level);
        // The producer is called from several threads at once; the cubes'
        // normals (as convert --store-normals gathers them) must make the
        // one-pass field.
        std::atomic<uint64_t> produced{0}, calls{0}, strays{0};
        std::mutex gather;
        std::vector<NormalRecord> normals;
        const auto built =
            OctreeVolume::buildByChunks(grid.extent, grid.xform, level, [&](const CoordBBox& box, VoxelRecords& out) {
                std::vector<NormalRecord> cube;
                out = chunks.voxelize(box, 2, SurfaceMode::Conservative, nullptr, &cube);
                for (const VoxelRecord& r : out) strays += box.contains(r.coord) ? 0 : 1;
                produced += out.size();
                ++calls;
                const std::lock_guard<std::mutex> lock(gather);
                normals.insert(normals.end(), cube.begin(), cube.end());
            });
        const std::vector<NormalRecord> got = NormalField::build(normals)->records();
        ASSERT_EQ(got.size(), wantNormals.size()) << "chunks of 2^" << level;
        for (size_t i = 0; i < got.size(); ++i) {
            EXPECT_EQ(got[i].coord, wantNormals[i].coord);
            EXPECT_EQ(got[i].code, wantNormals[i].code);
        }
        EXPECT_EQ(strays.load(), 0u) << "chunks of 2^" << level;
        EXPECT_EQ(produced.load(), one.size()) << "chunks of 2^" << level;
        uint64_t meeting = 1; // cubes of the tree that meet the extent (it starts at the tree's corner)
        for (int a = 0; a < 3; ++a) meeting *= uint64_t((grid.extent.dim(a) + (int64_t(1) << level) - 1) >> level);
        EXPECT_EQ(calls.load(), meeting) << "chunks of 2^" << level;
        EXPECT_EQ(built->buffer(), reference.buffer()) << "chunks of 2^" << level;
    }
}
