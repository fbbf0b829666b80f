// vdb_volume.cpp — VdbVolume on an openvdb::Int32Grid; the NanoVDB view;
// .vdb/.nvdb files (host).
#include "vdb_impl.h"
#include "vdb_contained_read.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/content_stamp.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/memory_budget.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/volume/normal_field.h"
#include "vdbvox/views/nanovdb_view.h"

#include <openvdb/io/File.h>
#include <openvdb/tools/GridTransformer.h>
#include <openvdb/tools/Prune.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/GridValidator.h>
#include <nanovdb/util/NanoToOpenVDB.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

namespace vdbvox {

namespace {

openvdb::Coord toVdb(const Coord& c)
{
    return openvdb::Coord(c.x, c.y, c.z);
}

void requireInside(const CoordBBox& extent, const Coord& c)
{
    VDBVOX_CHECK(extent.contains(c), "voxel (", c.x, ",", c.y, ",", c.z, ") is outside the volume extent [",
                 extent.min.x, ",", extent.min.y, ",", extent.min.z, "]..[", extent.max.x, ",", extent.max.y, ",",
                 extent.max.z, "]");
}

openvdb::Int32Grid::Ptr makeColourGrid(const Transform& xform)
{
    auto grid = openvdb::Int32Grid::create(0);
    grid->setName(kColourGridName);
    grid->setTransform(toOpenVdbTransform(xform));
    grid->setGridClass(openvdb::GRID_UNKNOWN);
    grid->insertMeta(kEncodingKey, openvdb::StringMetadata(kEncodingValue));
    return grid;
}

} // namespace

void initializeOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

namespace {

/// Why voxels mapped by the 3x3 matrix m are not axis-aligned cubes indexed
/// along the world axes, or empty when they are.
std::string misalignment(const double (&m)[3][3])
{
    const double size = std::abs(m[0][0]);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (r != c && !(std::abs(m[r][c]) < 1e-9 * size)) return "rotated relative to the world axes";
    if (!(m[0][0] > 0.0 && m[1][1] > 0.0 && m[2][2] > 0.0)) return "mirrored (a negative scale)";
    if (!(std::abs(m[1][1] - m[0][0]) <= 1e-9 * size && std::abs(m[2][2] - m[0][0]) <= 1e-9 * size))
        return detail::concat("not cubes (", m[0][0], " x ", m[1][1], " x ", m[2][2], ")");
    return {};
}

/// The 3x3 part of a linear map's affine matrix, exactly (row 3 is the
/// translation: OpenVDB multiplies row vectors).
void linearPart(const openvdb::math::Transform& t, double (&m)[3][3])
{
    const openvdb::Mat4d a = t.baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = a(r, c);
}

/// Our transform from a linear map's 3x3 matrix (either order: it must be
/// diagonal) and the world position of voxel 0's centre, the map's
/// translation.  Straight from the matrix, not from differences of mapped
/// points (Transform::voxelSize(), or OpenVDB simplifying a matrix into a
/// scale map), which drop low bits: 2/48 came back one ulp short and a
/// render's silhouette moved in ~150 of 4800 pixels.  A map that is not
/// axis-aligned cubes is refused here (foreign .vdb grids were resampled
/// before: alignToWorldAxes).
Transform transformFromMatrix(const double (&m)[3][3], const DVec3& centre0, const std::string& where)
{
    const std::string why = misalignment(m);
    VDBVOX_CHECK(why.empty(), where, ": the grid's voxels are ", why, "; vdbvox needs axis-aligned cubic voxels");
    return Transform(m[0][0], centre0 - DVec3(0.5 * m[0][0]));
}

Transform fromNanoVdbMap(const nanovdb::Map& map, const std::string& where)
{
    // mMatD and mVecD are the doubles openToNanoVDB copied from the OpenVDB
    // matrix; converting back through nanoToOpenVDB's transform would lose
    // the voxel size's last bit again.
    double m[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = map.mMatD[3 * r + c];
    return transformFromMatrix(m, DVec3(map.mVecD[0], map.mVecD[1], map.mVecD[2]), where);
}

/// Our exact transform from the metadata our files carry, where it agrees
/// with the grid's own map (a tool that moved the grid but kept the
/// metadata loses to the map).
Transform exactTransform(const openvdb::GridBase& grid, const Transform& fromMap)
{
    const auto size = grid.getMetadata<openvdb::DoubleMetadata>(kVoxelSizeKey);
    const auto origin = grid.getMetadata<openvdb::Vec3DMetadata>(kOriginKey);
    if (!size || !origin) return fromMap; // written before the metadata existed
    const Transform exact(size->value(), DVec3(origin->value().x(), origin->value().y(), origin->value().z()));
    const double tolerance = 1e-9 * fromMap.voxelSize();
    const DVec3 shift = glm::abs(exact.origin() - fromMap.origin());
    const bool agrees = std::abs(exact.voxelSize() - fromMap.voxelSize()) <= tolerance && shift.x <= tolerance &&
                        shift.y <= tolerance && shift.z <= tolerance;
    return agrees ? exact : fromMap;
}

/// Whether a linear map takes the index lattice onto a lattice of cubes
/// along the world axes (a rotation by quarter turns, a mirror, each row of
/// the matrix one entry of the same size): then every new voxel centre is an
/// old one, and resampling is a copy.
bool mapsLatticeOntoLattice(const double (&m)[3][3], double size)
{
    for (int r = 0; r < 3; ++r) {
        int entries = 0;
        for (int c = 0; c < 3; ++c) {
            const double v = std::abs(m[r][c]);
            if (std::abs(v - size) <= 1e-9 * size) ++entries;
            else if (!(v <= 1e-9 * size)) return false;
        }
        if (entries != 1) return false;
    }
    return true;
}

/// `grid` resampled onto `target` by OpenVDB's resampleToMatch: a level set
/// rebuilt as a level set on the new voxels; a fog by its nearest voxel
/// where the lattices coincide (exact), else trilinearly.
template <class GridT>
typename GridT::Ptr resampledOnto(const GridT& grid, const openvdb::math::Transform::Ptr& target, bool sameLattice)
{
    typename GridT::Ptr out = GridT::create(grid.background());
    out->setTransform(target);
    out->setGridClass(grid.getGridClass());
    out->setName(grid.getName());
    if (sameLattice) openvdb::tools::resampleToMatch<openvdb::tools::PointSampler>(grid, *out);
    else openvdb::tools::resampleToMatch<openvdb::tools::BoxSampler>(grid, *out);
    return out;
}

/// A foreign float or double grid whose voxels are rotated, mirrored or not
/// cubes, and its colour grid, resampled onto axis-aligned cubes of the
/// grid's finest voxel size, voxel 0's centre kept in place; `note` says
/// what was done.  Other grids pass unchanged (and are refused later with
/// the reason).
void alignToWorldAxes(openvdb::GridBase::Ptr& grid, openvdb::Vec3SGrid::Ptr& colours, const std::string& where,
                      std::string& note)
{
    const openvdb::math::Transform& t = grid->transform();
    if (!t.isLinear() || !(grid->isType<openvdb::FloatGrid>() || grid->isType<openvdb::DoubleGrid>())) return;
    double m[3][3];
    linearPart(t, m);
    const std::string why = misalignment(m);
    if (why.empty()) return;
    const openvdb::Vec3d sizes = t.voxelSize();
    const double size = std::min({sizes.x(), sizes.y(), sizes.z()});
    // Finer cubes than a stretched grid's coarse axes multiply its voxels:
    // checked against the memory budget before OpenVDB allocates them.
    const double growth = sizes.x() * sizes.y() * sizes.z() / (size * size * size);
    // Clamped before the casts (a double beyond uint64's range does not convert).
    const double expected = std::min(double(grid->activeVoxelCount()) * growth, 1e17);
    MemoryBudget::process().require(uint64_t(expected * 64.0),
                                    detail::concat(where, ": resampling onto cubes of ", size, " (its voxels are ", why,
                                                   "; about ", uint64_t(expected), " voxels, ", growth,
                                                   "x the file's)"));
    auto target = openvdb::math::Transform::createLinearTransform(size);
    target->postTranslate(t.indexToWorld(openvdb::Vec3d(0.0)));
    const bool same = mapsLatticeOntoLattice(m, size);
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid)) grid = resampledOnto(*f, target, same);
    else grid = resampledOnto(*openvdb::gridPtrCast<openvdb::DoubleGrid>(grid), target, same);
    if (colours) colours = resampledOnto(*colours, target, same);
    const char* how = grid->getGridClass() == openvdb::GRID_LEVEL_SET ? "the level set rebuilt"
                      : same                                          ? "voxel for voxel"
                                                                      : "trilinear";
    note = detail::concat("; its voxels were ", why, ", so it was resampled onto axis-aligned cubes of ", size,
                          " (OpenVDB resampleToMatch, ", how, ")");
}

} // namespace

openvdb::math::Transform::Ptr toOpenVdbTransform(const Transform& xform)
{
    auto t = openvdb::math::Transform::createLinearTransform(xform.voxelSize());
    const DVec3 centre0 = xform.origin() + DVec3(0.5 * xform.voxelSize());
    t->postTranslate(openvdb::Vec3d(centre0.x, centre0.y, centre0.z));
    return t;
}

Transform fromOpenVdbTransform(const openvdb::math::Transform& t, const std::string& where)
{
    VDBVOX_CHECK(t.isLinear(), where,
                 ": the grid's transform is not linear (e.g. a frustum), which vdbvox cannot "
                 "voxelize");
    double m[3][3];
    linearPart(t, m);
    const openvdb::Vec3d centre0 = t.baseMap()->getAffineMap()->getMat4().getTranslation();
    return transformFromMatrix(m, DVec3(centre0.x(), centre0.y(), centre0.z()), where);
}

VdbVolume::VdbVolume(const CoordBBox& extent, const Transform& xform) : mImpl(std::make_unique<Impl>())
{
    VDBVOX_CHECK(!extent.empty(), "a vdb volume needs a non-empty extent");
    initializeOpenVdb();
    setTransform(xform);
    mImpl->extent = extent;
    mImpl->grid = makeColourGrid(xform);
}

VdbVolume::VdbVolume(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}

VdbVolume::~VdbVolume()
{
    if (mImpl) retireContentStamp(mImpl->nanoStamp);
}

CoordBBox VdbVolume::extent() const
{
    return mImpl->extent;
}

CoordBBox VdbVolume::bounds() const
{
    std::lock_guard<std::mutex> lock(mImpl->mutex);
    if (mImpl->boundsStale) {
        const openvdb::CoordBBox b = mImpl->grid->evalActiveVoxelBoundingBox();
        mImpl->bounds = b.empty() ? CoordBBox()
                                  : CoordBBox(Coord(b.min().x(), b.min().y(), b.min().z()),
                                              Coord(b.max().x(), b.max().y(), b.max().z()));
        mImpl->boundsStale = false;
    }
    return mImpl->bounds;
}

uint64_t VdbVolume::activeVoxelCount() const
{
    return mImpl->grid->activeVoxelCount();
}

Rgba8 VdbVolume::getVoxel(const Coord& c) const
{
    return Rgba8(uint32_t(mImpl->grid->tree().getValue(toVdb(c))));
}

void VdbVolume::setVoxel(const Coord& c, Rgba8 value)
{
    requireInside(mImpl->extent, c);
    value = value.normalized();
    auto& tree = mImpl->grid->tree();
    if (value.isEmpty()) tree.setValueOff(toVdb(c), 0);
    else tree.setValueOn(toVdb(c), int32_t(value.packed()));
    std::lock_guard<std::mutex> lock(mImpl->mutex);
    mImpl->touched();
}

void VdbVolume::insertBatch(const VoxelRecord* voxels, size_t count)
{
    Stopwatch sw;
    for (size_t i = 0; i < count; ++i) requireInside(mImpl->extent, voxels[i].coord);
    const bool anyErase = std::any_of(voxels, voxels + count, [](const VoxelRecord& r) { return r.value.isEmpty(); });
    using Tree = openvdb::Int32Tree;
    constexpr size_t kSerialBelow = size_t(1) << 15;
    if (anyErase || count < kSerialBelow) {
        // Erasures must apply in order; small batches are not worth threads.
        openvdb::Int32Grid::Accessor acc = mImpl->grid->getAccessor();
        for (size_t i = 0; i < count; ++i) {
            const Rgba8 v = voxels[i].value.normalized();
            if (v.isEmpty()) acc.setValueOff(toVdb(voxels[i].coord), 0);
            else acc.setValueOn(toVdb(voxels[i].coord), int32_t(v.packed()));
        }
    } else {
        // Per-chunk trees built in parallel, then merged from the last chunk
        // back: OpenVDB's merge keeps the destination's value where both are
        // active, so later records win, as the interface promises.  The old
        // tree merges in last, filling only voxels the batch does not set.
        const size_t chunks = std::min<size_t>(64, (count + kSerialBelow - 1) / kSerialBelow);
        std::vector<std::unique_ptr<Tree>> trees(chunks);
        tbb::parallel_for(size_t(0), chunks, [&](size_t k) {
            trees[k] = std::make_unique<Tree>(0);
            openvdb::tree::ValueAccessor<Tree> acc(*trees[k]);
            const size_t begin = count * k / chunks, end = count * (k + 1) / chunks;
            for (size_t i = begin; i < end; ++i)
                acc.setValueOn(toVdb(voxels[i].coord), int32_t(voxels[i].value.normalized().packed()));
        });
        Tree& merged = *trees[chunks - 1];
        for (size_t k = chunks - 1; k-- > 0;) merged.merge(*trees[k], openvdb::MERGE_ACTIVE_STATES);
        if (!mImpl->grid->tree().empty()) merged.merge(mImpl->grid->tree(), openvdb::MERGE_ACTIVE_STATES);
        mImpl->grid->setTree(openvdb::Int32Tree::Ptr(trees[chunks - 1].release()));
    }
    std::lock_guard<std::mutex> lock(mImpl->mutex);
    mImpl->touched();
    mImpl->lastBuildMs = sw.milliseconds();
}

void VdbVolume::forEachActive(const std::function<void(const Coord&, Rgba8)>& fn) const
{
    for (auto it = mImpl->grid->cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) {
            const openvdb::Coord c = it.getCoord();
            fn(Coord(c.x(), c.y(), c.z()), Rgba8(uint32_t(*it)));
        } else {
            // An active tile: every voxel it covers.
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            for (auto c = box.beginXYZ(); c; ++c) fn(Coord((*c).x(), (*c).y(), (*c).z()), Rgba8(uint32_t(*it)));
        }
    }
}

size_t VdbVolume::memoryBytes() const
{
    return size_t(mImpl->grid->memUsage());
}

namespace {

/// Builds the NanoVDB copy if an edit made it stale.  Caller holds the mutex.
void refreshNano(const VdbVolume::Impl& impl)
{
    if (!impl.nanoStale) return;
    impl.nano = nanovdb::openToNanoVDB(*impl.grid, nanovdb::StatsMode::BBox, nanovdb::ChecksumMode::Disable);
    VDBVOX_CHECK(impl.nano.grid<int32_t>(), "internal: OpenToNanoVDB produced no int32 grid");
    impl.nanoStale = false;
    retireContentStamp(impl.nanoStamp);
    impl.nanoStamp = newContentStamp();
}

} // namespace

VolumeView VdbVolume::view() const
{
    const CoordBBox b = bounds();
    std::lock_guard<std::mutex> lock(mImpl->mutex);
    refreshNano(*mImpl);
    NanoVdbView v;
    v.grid = mImpl->nano.grid<int32_t>();
    v.gridBytes = mImpl->nano.size();
    v.activeBounds = b;
    v.contentStamp = mImpl->nanoStamp;
    return v;
}

size_t VdbVolume::nanoVdbBytes() const
{
    std::lock_guard<std::mutex> lock(mImpl->mutex);
    refreshNano(*mImpl);
    return size_t(mImpl->nano.size());
}

std::vector<uint64_t> VdbVolume::nodeCounts() const
{
    const std::vector<openvdb::Index32> counts = mImpl->grid->tree().nodeCount();
    // OpenVDB lists root-first is not guaranteed across versions: nodeCount()
    // returns leaf first (index 0) up to the root (last).
    return std::vector<uint64_t>(counts.begin(), counts.end());
}

Statistics VdbVolume::statistics() const
{
    Statistics s = Volume::statistics();
    const std::vector<uint64_t> counts = nodeCounts();
    std::string perLevel;
    for (size_t i = 0; i < counts.size(); ++i) perLevel += (i ? "," : "") + std::to_string(counts[i]);
    s.add("nodes_per_level_leaf_first", perLevel);
    s.add("openvdb_memory_bytes", uint64_t(mImpl->grid->memUsage()));
    s.add("nanovdb_bytes", uint64_t(nanoVdbBytes()));
    const uint64_t n = activeVoxelCount();
    s.add("nanovdb_bytes_per_active_voxel", n ? double(nanoVdbBytes()) / double(n) : 0.0);
    if (mImpl->lastBuildMs > 0.0) s.add("build_ms", mImpl->lastBuildMs);
    if (!mImpl->importNote.empty()) s.add("import", mImpl->importNote);
    return s;
}

namespace {

/// `density` (alpha / 255, fog volume) and `Cd` (linear RGB / 255) on the
/// topology of the packed colour grid: leaf by leaf in parallel (each leaf
/// reads the colour leaf at its origin), then the few tiles.
template <class GridT, class Convert>
typename GridT::Ptr channelGrid(const openvdb::Int32Grid& colour, const openvdb::math::Transform::Ptr& xform,
                                typename GridT::ValueType background, Convert convert)
{
    using TreeT = typename GridT::TreeType;
    auto grid = GridT::create(background);
    grid->setTree(typename TreeT::Ptr(new TreeT(colour.tree(), background, openvdb::TopologyCopy())));
    grid->setTransform(xform);
    std::vector<typename TreeT::LeafNodeType*> leaves;
    grid->tree().getNodes(leaves);
    const openvdb::Int32Tree& colours = colour.tree();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const auto* source = colours.probeConstLeaf(leaves[i]->origin());
            for (auto it = leaves[i]->beginValueOn(); it; ++it) it.setValue(convert(source->getValue(it.pos())));
        }
    });
    for (auto it = colour.cbeginValueOn(); it; ++it)
        if (!it.isVoxelValue()) grid->tree().addTile(it.getLevel(), it.getCoord(), convert(*it), true);
    return grid;
}

float alphaOf(int32_t packed)
{
    return float(uint32_t(packed) & 0xffu) / 255.0f;
}

openvdb::Vec3s rgbOf(int32_t packed)
{
    const uint32_t p = uint32_t(packed);
    return openvdb::Vec3s(float(p >> 24) / 255.0f, float((p >> 16) & 0xffu) / 255.0f, float((p >> 8) & 0xffu) / 255.0f);
}

uint32_t byteOf(float v)
{
    return uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

/// Our packed colours back from `density` and `Cd` (exact: the floats hold
/// byte / 255).  A voxel active in density but not in Cd keeps grey.
openvdb::Int32Grid::Ptr colourFromChannels(const openvdb::FloatGrid& density, const openvdb::Vec3SGrid* cd)
{
    auto out = openvdb::Int32Grid::create(0);
    out->setTree(openvdb::Int32Tree::Ptr(new openvdb::Int32Tree(density.tree(), 0, openvdb::TopologyCopy())));
    out->setTransform(density.transform().copy());
    auto cdAcc = cd ? std::optional<openvdb::Vec3SGrid::ConstAccessor>(cd->getConstAccessor()) : std::nullopt;
    auto dAcc = density.getConstAccessor();
    auto pack = [&](const openvdb::Coord& ijk) {
        const uint32_t a = byteOf(dAcc.getValue(ijk));
        const openvdb::Vec3s c = cdAcc ? cdAcc->getValue(ijk) : openvdb::Vec3s(200.0f / 255.0f);
        return int32_t((byteOf(c.x()) << 24) | (byteOf(c.y()) << 16) | (byteOf(c.z()) << 8) | a);
    };
    // A tile is uniform: the value at its first voxel speaks for all of it.
    for (auto it = out->beginValueOn(); it; ++it) it.setValue(pack(it.getCoord()));
    return out;
}

} // namespace

namespace {

/// The grid other tools read our stored normals from: unit Vec3s at the
/// voxels that have one, a normal-vector grid (VEC_COVARIANT_NORMALIZE) on
/// the volume's transform.
constexpr const char* kNormalGridName = "normal";
/// Beside it, where the voxels carry contours (views/normal_view.h): a float
/// grid of each contour's 16 bits as an integer value (lo + 256 hi, exact in
/// float), active only at voxels whose slab is narrower than their cube.
/// Float, not int32: python3-openvdb refuses a whole file that holds an
/// int32 grid.
constexpr const char* kContourGridName = "normal_contour";

openvdb::Vec3SGrid::Ptr normalGrid(const NormalField& field, const openvdb::math::Transform::Ptr& xform)
{
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName(kNormalGridName);
    grid->setTransform(xform);
    grid->setGridClass(openvdb::GRID_UNKNOWN);
    grid->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
    grid->setSaveFloatAsHalf(false);
    auto acc = grid->getAccessor();
    field.forEach([&](const NormalRecord& r) {
        const Vec3 n = decodeOctahedral(r.code);
        acc.setValue(openvdb::Coord(r.coord.x, r.coord.y, r.coord.z), openvdb::Vec3s(n.x, n.y, n.z));
    });
    return grid;
}

openvdb::FloatGrid::Ptr contourGrid(const NormalField& field, const openvdb::math::Transform::Ptr& xform)
{
    auto grid = openvdb::FloatGrid::create(float(kNoContour));
    grid->setName(kContourGridName);
    grid->setTransform(xform);
    grid->setGridClass(openvdb::GRID_UNKNOWN);
    grid->setSaveFloatAsHalf(false); // half holds whole numbers only to 2048
    auto acc = grid->getAccessor();
    field.forEach([&](const NormalRecord& r) {
        if (r.contour != kNoContour) acc.setValue(openvdb::Coord(r.coord.x, r.coord.y, r.coord.z), float(r.contour));
    });
    return grid;
}

/// Our stored normals from a normal grid (any non-zero vector of an active
/// voxel), with the contours of a contour grid beside it (values that are not
/// whole numbers of 16 bits are ignored: no contour).
std::shared_ptr<const NormalField> normalsFromGrid(const openvdb::Vec3SGrid& grid, const openvdb::FloatGrid* contours)
{
    std::vector<NormalRecord> records;
    records.reserve(size_t(grid.activeVoxelCount()));
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const openvdb::Vec3s v = *it;
        const Vec3 n(v.x(), v.y(), v.z());
        if (!(glm::dot(n, n) > 0.0f) || !std::isfinite(glm::dot(n, n))) continue;
        if (it.isVoxelValue()) {
            const openvdb::Coord c = it.getCoord();
            records.push_back({Coord(c.x(), c.y(), c.z()), encodeOctahedral(n)});
        } else { // a tile: every voxel it covers
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            for (auto p = box.begin(); p; ++p)
                records.push_back({Coord((*p).x(), (*p).y(), (*p).z()), encodeOctahedral(n)});
        }
    }
    if (contours) {
        auto acc = contours->getConstAccessor();
        for (NormalRecord& r : records) {
            float v = 0.0f;
            if (acc.probeValue(openvdb::Coord(r.coord.x, r.coord.y, r.coord.z), v) && v >= 0.0f && v <= 65535.0f &&
                v == std::floor(v))
                r.contour = uint16_t(v);
        }
    }
    return NormalField::build(std::move(records));
}

} // namespace

void VdbVolume::save(const std::string& path) const
{
    checkWritable(path);
    // Uniform regions (a solid's inside) become tiles before the channels
    // are made: the float and Vec3 copies then cost a fraction of 16 B per
    // voxel, and the file shrinks alike.  Lossless (tolerance 0).
    // Every grid gets one transform made from ours, never a copy: OpenVDB's
    // Transform(map) constructor, which copy() and deepCopy() go through,
    // simplifies a linear map by differences of mapped points and rounds
    // the scale (2/48 came out 3 ulps long).
    const openvdb::math::Transform::Ptr xform = toOpenVdbTransform(transform());
    openvdb::Int32Grid::Ptr colour = mImpl->grid->deepCopy();
    openvdb::tools::pruneInactive(colour->tree());
    openvdb::tools::prune(colour->tree());
    auto density = channelGrid<openvdb::FloatGrid>(*colour, xform, 0.0f, alphaOf);
    density->setName(kDensityGridName);
    density->setGridClass(openvdb::GRID_FOG_VOLUME);
    density->setSaveFloatAsHalf(false);
    density->insertMeta(kEncodingKey, openvdb::StringMetadata(kDensityEncodingValue));
    density->insertMeta("vdbvox_extent_min", openvdb::Vec3IMetadata(openvdb::Vec3i(
                                                 mImpl->extent.min.x, mImpl->extent.min.y, mImpl->extent.min.z)));
    density->insertMeta("vdbvox_extent_max", openvdb::Vec3IMetadata(openvdb::Vec3i(
                                                 mImpl->extent.max.x, mImpl->extent.max.y, mImpl->extent.max.z)));
    // The transform's exact doubles: OpenVDB stores the centre of voxel 0,
    // and origin + size/2 - size/2 need not give the origin back bit for bit.
    density->insertMeta(kVoxelSizeKey, openvdb::DoubleMetadata(transform().voxelSize()));
    density->insertMeta(kOriginKey, openvdb::Vec3DMetadata(openvdb::Vec3d(
                                        transform().origin().x, transform().origin().y, transform().origin().z)));
    auto cd = channelGrid<openvdb::Vec3SGrid>(*colour, xform, openvdb::Vec3s(0.0f), rgbOf);
    cd->setName(kCdGridName);
    cd->setGridClass(openvdb::GRID_UNKNOWN);
    cd->setVectorType(openvdb::VEC_INVARIANT); // a colour: not transformed with the grid
    cd->setSaveFloatAsHalf(false);
    // OpenVDB writes a file's grids in one call (io::File::write takes them
    // all; there is no append), so the channels must coexist; the pruned
    // copy they were made from need not (a quarter of the peak at 4096^3).
    colour.reset();
    const std::string temp = temporarySiblingPath(path);
    try {
        openvdb::io::File file(temp);
        // ZIP, not the faster Blosc: OpenVDB 10's Blosc reader crashes on a
        // damaged block (VdbImport.DamagedFilesAreClearErrors), where zlib
        // reports the damage and the load fails with a sentence.
        file.setCompression(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
        openvdb::GridPtrVec grids{density, cd};
        if (normals()) grids.push_back(normalGrid(*normals(), xform));
        if (normals() && normals()->hasContours()) grids.push_back(contourGrid(*normals(), xform));
        openvdb::MetaMap meta;
        meta.insertMeta("creator", openvdb::StringMetadata("vdbvox"));
        file.write(grids, meta);
        file.close();
    } catch (const std::exception& e) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw Error(path + ": writing the .vdb failed (" + e.what() + ")");
    }
    replaceFile(temp, path);
}

void VdbVolume::saveNanoVdb(const std::string& path) const
{
    checkWritable(path);
    const std::string temp = temporarySiblingPath(path);
    try {
        // Two grids: first our int32 colours (what loadNanoVdb reads and the
        // renderers traverse), then a float `density` (alpha / 255) for
        // NanoVDB's own fog renderers.  Both with full checksums (the render
        // copy skips its, for speed), so loadNanoVdb can tell a damaged file.
        const openvdb::math::Transform::Ptr xform = toOpenVdbTransform(transform()); // not a copy (save())
        openvdb::Int32Grid::Ptr colour = mImpl->grid->deepCopy();
        colour->setTransform(xform);
        openvdb::tools::pruneInactive(colour->tree());
        auto density = channelGrid<openvdb::FloatGrid>(*colour, xform, 0.0f, alphaOf);
        density->setName(kDensityGridName);
        density->setGridClass(openvdb::GRID_FOG_VOLUME);
        std::vector<nanovdb::GridHandle<nanovdb::HostBuffer>> handles;
        handles.push_back(nanovdb::openToNanoVDB(*colour, nanovdb::StatsMode::BBox, nanovdb::ChecksumMode::Full));
        handles.push_back(nanovdb::openToNanoVDB(*density, nanovdb::StatsMode::Default, nanovdb::ChecksumMode::Full));
        nanovdb::io::writeGrids(temp, handles, nanovdb::io::Codec::NONE);
    } catch (const std::exception& e) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw Error(path + ": writing the .nvdb failed (" + e.what() + ")");
    }
    replaceFile(temp, path);
}

bool VdbVolume::isVdbFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    int64_t magic = 0;
    return in.read(reinterpret_cast<char*>(&magic), sizeof magic) && magic == int64_t(openvdb::OPENVDB_MAGIC);
}

namespace {

/// Makes `grid` the volume's colour grid: values with alpha 0 are not voxels
/// (dropped from the active set), and it gets our name and encoding mark.
void adoptColourGrid(VdbVolume::Impl& impl, openvdb::Int32Grid::Ptr grid)
{
    impl.grid = std::move(grid);
    for (auto it = impl.grid->beginValueOn(); it; ++it)
        if ((uint32_t(*it) & 0xffu) == 0) it.setValueOff();
}

void markColourGrid(VdbVolume::Impl& impl)
{
    impl.grid->setName(kColourGridName);
    impl.grid->insertMeta(kEncodingKey, openvdb::StringMetadata(kEncodingValue));
}

/// The extent of a grid without our extent metadata: its active bounding box.
CoordBBox activeExtent(const openvdb::Int32Grid& grid, const std::string& where)
{
    const openvdb::CoordBBox b = grid.evalActiveVoxelBoundingBox();
    VDBVOX_CHECK(!b.empty(), where, " has no active voxels: nothing to load");
    return CoordBBox(Coord(b.min().x(), b.min().y(), b.min().z()), Coord(b.max().x(), b.max().y(), b.max().z()));
}

} // namespace

bool VdbVolume::isNanoVdbFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    uint64_t magic = 0;
    return in.read(reinterpret_cast<char*>(&magic), sizeof magic) && magic == uint64_t(NANOVDB_MAGIC_NUMBER);
}

std::unique_ptr<VdbVolume> VdbVolume::loadNanoVdb(const std::string& path)
{
    initializeOpenVdb();
    std::error_code ec;
    VDBVOX_CHECK(std::filesystem::exists(path, ec), path, ": no such file");
    VDBVOX_CHECK(isNanoVdbFile(path), path, ": not a NanoVDB file (the first 8 bytes are not 'NanoVDB0')");
    nanovdb::GridHandle<nanovdb::HostBuffer> handle;
    try {
        handle = nanovdb::io::readGrid<nanovdb::HostBuffer>(path);
    } catch (const std::exception& e) {
        throw Error(path + ": cannot read the .nvdb (" + e.what() + "); the file may be truncated or corrupted");
    }
    VDBVOX_CHECK(handle.size() > 0, path, ": the file holds no grid");
    openvdb::GridBase::Ptr grid;
    std::string note;
    if (const auto* g = handle.grid<int32_t>()) {
        VDBVOX_CHECK(nanovdb::isValid(*g, true, false), path,
                     ": the NanoVDB grid fails validation (checksum or node "
                     "layout): the file is damaged");
        grid = nanovdb::nanoToOpenVDB(*g);
    } else if (const auto* f = handle.grid<float>()) {
        VDBVOX_CHECK(nanovdb::isValid(*f, true, false), path,
                     ": the NanoVDB grid fails validation: the file is damaged");
        grid = nanovdb::nanoToOpenVDB(*f);
    } else {
        throw Error(path + ": the NanoVDB grid holds " + nanovdb::toStr(handle.gridMetaData()->gridType()) +
                    " values; vdbvox reads int32 (its own colours) and float (fog) grids");
    }
    const std::string where = path + ": NanoVDB grid '" + handle.gridMetaData()->shortGridName() + "'";
    auto impl = std::make_unique<Impl>();
    const Transform xform = fromNanoVdbMap(handle.gridMetaData()->map(), where);
    if (grid->isType<openvdb::Int32Grid>()) {
        adoptColourGrid(*impl, openvdb::gridPtrCast<openvdb::Int32Grid>(grid));
    } else {
        impl->grid = importForeignGrid(grid, VdbImportOptions{}, where, impl->importNote);
    }
    // nanoToOpenVDB's transform came through OpenVDB's simplification,
    // which rounds the scale; the grid carries the exact one, as saved.
    impl->grid->setTransform(toOpenVdbTransform(xform));
    markColourGrid(*impl);
    impl->extent = activeExtent(*impl->grid, where);
    std::unique_ptr<VdbVolume> vol(new VdbVolume(std::move(impl)));
    vol->setTransform(xform);
    return vol;
}

uint64_t VdbVolume::estimateBytes(const CoordBBox&, uint64_t expectedVoxels)
{
    // Leaf nodes of 8^3 int32 values dominate; a thin surface fills maybe 1/8
    // of each leaf it touches, so budget 40 bytes per voxel plus the NanoVDB copy.
    return 64 * expectedVoxels + (uint64_t(1) << 20);
}

std::unique_ptr<VdbVolume> VdbVolume::load(const std::string& path, const VdbImportOptions& options)
{
    initializeOpenVdb();
    std::error_code ec;
    VDBVOX_CHECK(std::filesystem::exists(path, ec), path, ": no such file");
    VDBVOX_CHECK(isVdbFile(path), path, ": not an OpenVDB file (the first 8 bytes are not the VDB magic number)");
    // In a child process: a damaged file that makes OpenVDB abort must not
    // take the caller with it (vdb_contained_read.h).
    const openvdb::GridPtrVecPtr grids = readVdbGridsContained(path);
    VDBVOX_CHECK(grids && !grids->empty(), path, ": the file holds no grids");

    std::string names;
    for (size_t i = 0; i < grids->size(); ++i)
        names += (i ? ", " : "") + std::string("#") + std::to_string(i) + " '" + (*grids)[i]->getName() + "' (" +
                 (*grids)[i]->valueType() + ")";
    // Ours: a `density` float grid marked with our encoding (with its `Cd`),
    // or an older file's int32 `colour` grid.
    auto isOurDensity = [](const openvdb::GridBase::Ptr& g) {
        const auto mark = g->getMetadata<openvdb::StringMetadata>(kEncodingKey);
        return g->isType<openvdb::FloatGrid>() && mark && mark->value() == kDensityEncodingValue;
    };
    auto isOurColour = [](const openvdb::GridBase::Ptr& g) {
        return g->isType<openvdb::Int32Grid>() && g->getMetadata<openvdb::StringMetadata>(kEncodingKey);
    };
    openvdb::GridBase::Ptr chosen;
    if (options.gridName.empty()) {
        for (const auto& g : *grids)
            if (!chosen && (isOurDensity(g) || isOurColour(g))) chosen = g;
        if (!chosen)
            for (const auto& g : *grids)
                if (g->isType<openvdb::FloatGrid>() || g->isType<openvdb::DoubleGrid>() ||
                    g->isType<openvdb::Int32Grid>()) {
                    chosen = g;
                    break;
                }
        if (!chosen) chosen = grids->front(); // gives the precise refusal below
    } else if (options.gridName[0] == '#') {
        char* end = nullptr;
        const long index = std::strtol(options.gridName.c_str() + 1, &end, 10);
        VDBVOX_CHECK(end && *end == '\0' && index >= 0 && size_t(index) < grids->size(), path, ": no grid ",
                     options.gridName, " (the file holds ", names, ")");
        chosen = (*grids)[size_t(index)];
    } else {
        for (const auto& g : *grids)
            if (g->getName() == options.gridName) {
                chosen = g;
                break;
            }
        VDBVOX_CHECK(chosen, path, ": no grid named '", options.gridName, "' (the file holds ", names, ")");
    }
    const std::string where = path + ": grid '" + chosen->getName() + "'";
    const std::string type = chosen->valueType();
    if (type == "ptdataidx32" || type == "ptdataidx64") {
        // --grid helps only when the file has a grid that is not points.
        std::string voxelGrids;
        for (size_t i = 0; i < grids->size(); ++i) {
            const std::string t = (*grids)[i]->valueType();
            if (t != "ptdataidx32" && t != "ptdataidx64")
                voxelGrids += (voxelGrids.empty() ? "" : ", ") + std::string("'") + (*grids)[i]->getName() + "'";
        }
        throw Error(where + " holds point data (OpenVDB points), not voxels, and vdbvox does not voxelize points: " +
                    (voxelGrids.empty() ? std::string("the file has no voxel grid; rasterize the points into a "
                                                      "volume first (e.g. OpenVDB's points-to-volume tools)")
                                        : "pick a voxel grid with --grid (" + voxelGrids + ")"));
    }
    // A colour grid beside a fog: Cd (Houdini's name, and ours) or color, on
    // the same transform.
    openvdb::Vec3SGrid::Ptr colours;
    for (const auto& g : *grids)
        if (!colours && g != chosen && g->isType<openvdb::Vec3SGrid>() &&
            (g->getName() == kCdGridName || g->getName() == "color" || g->getName() == "colour") &&
            g->transform() == chosen->transform())
            colours = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g);

    auto impl = std::make_unique<Impl>();
    const bool ours = isOurDensity(chosen) || isOurColour(chosen);
    // A foreign grid at any linear map (Houdini's and Blender's often carry
    // rotations and non-cubic scales): resampled, not refused.  Ours are
    // always axis-aligned cubes.
    std::string resampled;
    if (!ours) alignToWorldAxes(chosen, colours, where, resampled);
    const Transform mapped = fromOpenVdbTransform(chosen->transform(), where);
    const Transform xform = ours ? exactTransform(*chosen, mapped) : mapped;
    std::vector<NormalRecord> gradients; // a level set's, with options.levelSetNormals
    if (isOurColour(chosen)) {
        adoptColourGrid(*impl, openvdb::gridPtrCast<openvdb::Int32Grid>(chosen));
    } else if (isOurDensity(chosen)) {
        adoptColourGrid(*impl, colourFromChannels(*openvdb::gridPtrCast<openvdb::FloatGrid>(chosen), colours.get()));
    } else {
        impl->grid = importForeignGrid(chosen, options, where, impl->importNote, colours.get(), &gradients);
        impl->importNote += resampled;
    }
    impl->grid->setTransform(toOpenVdbTransform(xform)); // exact, not a (rounding) copy
    markColourGrid(*impl);

    const auto emin = chosen->getMetadata<openvdb::Vec3IMetadata>("vdbvox_extent_min");
    const auto emax = chosen->getMetadata<openvdb::Vec3IMetadata>("vdbvox_extent_max");
    if (ours && emin && emax) {
        impl->extent = CoordBBox(Coord(emin->value().x(), emin->value().y(), emin->value().z()),
                                 Coord(emax->value().x(), emax->value().y(), emax->value().z()));
        // A damaged tile can switch on a region outside the declared extent
        // (found by the fuzzer): every voxel must lie inside the volume's extent.
        const openvdb::CoordBBox active = impl->grid->evalActiveVoxelBoundingBox();
        if (!active.empty()) {
            const CoordBBox a(Coord(active.min().x(), active.min().y(), active.min().z()),
                              Coord(active.max().x(), active.max().y(), active.max().z()));
            VDBVOX_CHECK(impl->extent.contains(a.min) && impl->extent.contains(a.max), where, ": active voxels reach ",
                         a.min.x, ",", a.min.y, ",", a.min.z, " .. ", a.max.x, ",", a.max.y, ",", a.max.z,
                         ", outside the extent ", impl->extent.min.x, ",", impl->extent.min.y, ",", impl->extent.min.z,
                         " .. ", impl->extent.max.x, ",", impl->extent.max.y, ",", impl->extent.max.z,
                         " its vdbvox metadata declares: the file is damaged");
        }
    } else {
        impl->extent = activeExtent(*impl->grid, where);
    }
    std::unique_ptr<VdbVolume> vol(new VdbVolume(std::move(impl)));
    vol->setTransform(xform);
    if (!gradients.empty()) vol->setNormals(NormalField::build(std::move(gradients)));
    // Stored normals: our `normal` grid on the chosen grid's transform, and
    // the contours beside it.
    openvdb::FloatGrid::Ptr contours;
    for (const auto& g : *grids)
        if (g != chosen && g->isType<openvdb::FloatGrid>() && g->getName() == kContourGridName &&
            g->transform() == chosen->transform())
            contours = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    for (const auto& g : *grids)
        if (g != chosen && g->isType<openvdb::Vec3SGrid>() && g->getName() == kNormalGridName &&
            g->transform() == chosen->transform()) {
            vol->setNormals(normalsFromGrid(*openvdb::gridPtrCast<openvdb::Vec3SGrid>(g), contours.get()));
            break;
        }
    return vol;
}

void registerVdbBackend(BackendRegistry& registry)
{
    BackendEntry e;
    e.name = VdbVolume::kName;
    e.description = "OpenVDB tree (.vdb: float density + Vec3s Cd grids), rendered through NanoVDB";
    e.extensions = {VdbVolume::kExtension};
    e.canRead = &VdbVolume::isVdbFile;
    e.create = [](const CoordBBox& extent, const Transform& xform) -> std::unique_ptr<Volume> {
        return std::make_unique<VdbVolume>(extent, xform);
    };
    e.open = [](const std::string& path, const OpenOptions& o) -> std::unique_ptr<Volume> {
        VdbImportOptions options;
        options.gridName = o.gridName;
        options.levelSetInterior = o.levelSetInterior;
        options.levelSetNormals = o.levelSetNormals;
        options.densityScale = o.densityScale;
        return VdbVolume::load(path, options);
    };
    e.estimateBytes = &VdbVolume::estimateBytes;
    registry.add(std::move(e));

    // .nvdb: a file format read into and written from the vdb backend.
    BackendEntry n;
    n.name = "nanovdb";
    n.description = "NanoVDB grid files (.nvdb; read into the vdb backend, written from it)";
    n.extensions = {".nvdb"};
    n.canRead = &VdbVolume::isNanoVdbFile;
    n.storage = VdbVolume::kName;
    n.open = [](const std::string& path, const OpenOptions&) -> std::unique_ptr<Volume> {
        return VdbVolume::loadNanoVdb(path);
    };
    n.estimateBytes = &VdbVolume::estimateBytes;
    n.write = [](const Volume& volume, const std::string& path) {
        if (const auto* v = dynamic_cast<const VdbVolume*>(&volume)) {
            v->saveNanoVdb(path);
            return;
        }
        const auto converted = convertVolume(volume, *BackendRegistry::global().byName(VdbVolume::kName));
        static_cast<const VdbVolume&>(*converted).saveNanoVdb(path);
    };
    registry.add(std::move(n));
}

} // namespace vdbvox
