// normal_field.cpp — building, walking and (de)serialising the stored
// normals (host).  Layout: views/normal_view.h; file form: normal_field.h.
#include "vdbvox/volume/normal_field.h"

#include "vdbvox/base/content_stamp.h"
#include "vdbvox/base/radix_sort.h"

#include "vdbvox/base/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

namespace vdbvox {

namespace {

uint32_t bitInBrick(const Coord& c)
{
    return uint32_t(c.x & 7) | (uint32_t(c.y & 7) << 3) | (uint32_t(c.z & 7) << 6);
}

/// Brick coordinates (the corner / 8) as the file stores them.
uint64_t keyOfBrick(int32_t bx, int32_t by, int32_t bz)
{
    return packBrickKey(Coord(bx * 8, by * 8, bz * 8));
}

/// Each brick's key, by brick index.  Bricks are stored in key order and
/// the table maps keys to them, so the keys are recovered from the table.
std::vector<uint64_t> brickKeys(const NormalView& v)
{
    std::vector<uint64_t> keyOf(size_t(v.brickCount), 0);
    for (uint64_t s = 0; s < v.slots; ++s)
        if (v.slotKey(s) != kEmptyNormalKey) keyOf[v.slotBrick(s)] = v.slotKey(s);
    return keyOf;
}

constexpr char kSectionTag[8] = {'V', 'X', 'N', 'O', 'R', 'M', 'A', 'L'};
constexpr char kContourSectionTag[8] = {'V', 'X', 'N', 'O', 'R', 'M', 'C', 'T'};

constexpr int32_t kMaxBrickAxis = (int32_t(1) << 20) - 1;

/// The band (views/brick_band.h) of the voxels of `brick`:
/// its normal the mean of their normals, its range the union of each
/// voxel's range of u . (x - centre) over the points a ray may take it at —
/// its contour's slab inside its cube, or the whole cube for a voxel without
/// a contour.  Disabled for a brick with no contour, or whose normals cancel.
BrickBand bandOfBrick(const NormalView& v, const NormalBrick& brick)
{
    BrickBand band = BrickBand::none();
    struct Voxel {
        int x, y, z;
        uint32_t entry;
    };
    Voxel voxels[512];
    int n = 0;
    // The brick's entries lie in mask order from brick.first (entries of
    // 4 bytes: a field with contours).
    const uint32_t* entries = reinterpret_cast<const uint32_t*>(v.data + v.codesOffset) + brick.first;
    // The band's normal: the mean of the voxels' octahedron points (any
    // normal gives a true band; one near the surface's gives a thin one).
    double u[3] = {0.0, 0.0, 0.0};
    for (int z = 0; z < 8; ++z)
        for (uint64_t bits = brick.mask[z]; bits; bits &= bits - 1) {
            const int b = __builtin_ctzll(bits);
            Voxel& voxel = voxels[n];
            voxel = {b & 7, b >> 3, z, entries[n]};
            ++n;
            if (uint16_t(voxel.entry >> 16) == kNoContour) continue;
            const Vec3 point = octahedronPoint(uint16_t(voxel.entry & 0xFFFFu));
            for (int a = 0; a < 3; ++a) u[a] += double(axisOf(point, a));
        }
    const double length = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    if (!(length > 1e-3)) return band;
    for (double& c : u) c /= length;
    const double uL1 = std::fabs(u[0]) + std::fabs(u[1]) + std::fabs(u[2]);
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < n; ++i) {
        const Voxel& voxel = voxels[i];
        // u . (the voxel's centre - the brick's)
        const double offset = u[0] * (voxel.x - 3.5) + u[1] * (voxel.y - 3.5) + u[2] * (voxel.z - 3.5);
        // The whole cube: |u . y| <= |u|_1 / 2 for y in [-1/2, 1/2]^3.
        double rLo = -0.5 * uL1, rHi = 0.5 * uL1;
        if (uint16_t(voxel.entry >> 16) != kNoContour) {
            // The contour test's own plane and slab (the octahedron point m,
            // |m|_1 = 1; lo and hi with its slack): u = alpha m + w, so
            // u . y = alpha (m . y) + w . y, with m . y inside the slab and
            // |w . y| <= |w|_1 / 2 inside the cube (and by a rounding more
            // just outside it, which the interval's margin covers).  The
            // exact extremes over the slab's piece of the cube, at its
            // vertices (the cube's corners inside the slab, its edges'
            // crossings with the two planes), took 3% more steps off the
            // bunny at 512^3 for a build ten times longer (~100 ms as the
            // model loads; this one: 8 ms on 2 threads).
            const Vec3 m = octahedronPoint(uint16_t(voxel.entry & 0xFFFFu));
            float sLo = 0.0f, sHi = 0.0f;
            decodeContour(uint16_t(voxel.entry >> 16), sLo, sHi);
            const double mx = m.x, my = m.y, mz = m.z;
            const double alpha = (u[0] * mx + u[1] * my + u[2] * mz) / (mx * mx + my * my + mz * mz);
            const double wL1 =
                std::fabs(u[0] - alpha * mx) + std::fabs(u[1] - alpha * my) + std::fabs(u[2] - alpha * mz);
            const double a0 = alpha * sLo, a1 = alpha * sHi;
            rLo = std::max(rLo, std::min(a0, a1) - 0.5 * wL1);
            rHi = std::min(rHi, std::max(a0, a1) + 0.5 * wL1);
        }
        lo = std::min(lo, offset + rLo);
        hi = std::max(hi, offset + rHi);
    }
    if (!(lo <= hi)) return band;
    for (int a = 0; a < 3; ++a) band.u[a] = float(u[a]);
    // The float normal differs from u by a rounding: points within 7 voxels
    // of the brick's centre move by < 1e-6 along it, inside the margin of
    // bandInterval().
    setBandRange(band, lo, hi);
    return band;
}

} // namespace

std::shared_ptr<const NormalField> NormalField::build(std::vector<NormalRecord> records)
{
    // By brick key, then bit; stable, so of equal voxels the last record stays last.
    int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN}; // brick coords
    for (const NormalRecord& r : records)
        for (int a = 0; a < 3; ++a) {
            VDBVOX_CHECK(r.coord[a] >> 3 >= -kMaxBrickAxis - 1 && r.coord[a] >> 3 <= kMaxBrickAxis,
                         "a stored normal at index ", r.coord[a], " lies beyond the normal field's +-2^23 voxels");
            lo[a] = std::min(lo[a], r.coord[a] >> 3);
            hi[a] = std::max(hi[a], r.coord[a] >> 3);
        }
    // The brick key's order is (x, y, z) of the brick, then the bit: the
    // same order as one integer of the bricks' offsets from the lowest and
    // the bit, which the parallel radix sort takes whenever it fits 64 bits
    // (any field under 2^18 bricks a side: 2 M voxels).
    int bits[3] = {0, 0, 0};
    for (int a = 0; a < 3 && !records.empty(); ++a)
        while ((int64_t(1) << bits[a]) <= int64_t(hi[a]) - int64_t(lo[a])) ++bits[a];
    if (bits[0] + bits[1] + bits[2] + 9 <= 64) {
        stableRadixSort(records, [&](const NormalRecord& r) {
            return (((uint64_t(r.coord.x >> 3) - uint64_t(lo[0])) << (bits[1] + bits[2] + 9)) |
                    ((uint64_t(r.coord.y >> 3) - uint64_t(lo[1])) << (bits[2] + 9)) |
                    ((uint64_t(r.coord.z >> 3) - uint64_t(lo[2])) << 9) | uint64_t(bitInBrick(r.coord)));
        });
    } else {
        std::stable_sort(records.begin(), records.end(), [](const NormalRecord& a, const NormalRecord& b) {
            const uint64_t ka = packBrickKey(a.coord), kb = packBrickKey(b.coord);
            if (ka != kb) return ka < kb;
            return bitInBrick(a.coord) < bitInBrick(b.coord);
        });
    }
    std::vector<uint64_t> keys, masks;
    std::vector<uint16_t> codes, contours;
    codes.reserve(records.size());
    contours.reserve(records.size());
    for (size_t j = 0; j < records.size(); ++j) {
        const NormalRecord& r = records[j];
        const uint64_t key = packBrickKey(r.coord);
        const uint32_t bit = bitInBrick(r.coord);
        if (j + 1 < records.size() && packBrickKey(records[j + 1].coord) == key &&
            bitInBrick(records[j + 1].coord) == bit)
            continue; // a later record of the same voxel wins
        if (keys.empty() || keys.back() != key) {
            keys.push_back(key);
            masks.resize(masks.size() + 8, 0);
        }
        masks[masks.size() - 8 + (bit >> 6)] |= uint64_t(1) << (bit & 63u);
        codes.push_back(r.code);
        contours.push_back(r.contour);
    }
    return fromBricks(keys, masks, codes, contours);
}

std::shared_ptr<const NormalField> NormalField::fromBricks(const std::vector<uint64_t>& keys,
                                                           const std::vector<uint64_t>& masks,
                                                           const std::vector<uint16_t>& codes,
                                                           const std::vector<uint16_t>& contours)
{
    std::shared_ptr<NormalField> field(new NormalField());
    if (keys.empty()) return field;
    VDBVOX_CHECK(contours.empty() || contours.size() == codes.size(), "internal: ", contours.size(), " contours for ",
                 codes.size(), " normals");
    field->mContourCount =
        uint64_t(std::count_if(contours.begin(), contours.end(), [](uint16_t c) { return c != kNoContour; }));
    const bool withContours = field->mContourCount != 0;
    const uint64_t entryBytes = withContours ? 4 : 2;
    uint64_t slots = 16;
    while (slots < 2 * keys.size()) slots *= 2;
    const uint64_t bricksOffset = alignUp(slots * 8 + slots * 4, 8);
    const uint64_t codesOffset = bricksOffset + keys.size() * sizeof(NormalBrick);
    const uint64_t bandsOffset = withContours ? alignUp(codesOffset + codes.size() * entryBytes, 8) : 0;
    const uint64_t bytes = withContours ? alignUp(bandsOffset + keys.size() * sizeof(BrickBand), 8)
                                        : alignUp(codesOffset + codes.size() * entryBytes, 8);
    field->mBuffer.assign(size_t(bytes), 0);
    uint8_t* data = field->mBuffer.data();
    auto* table = reinterpret_cast<uint64_t*>(data);
    auto* brickOf = reinterpret_cast<uint32_t*>(data + slots * 8);
    auto* bricks = reinterpret_cast<NormalBrick*>(data + bricksOffset);
    std::fill(table, table + slots, kEmptyNormalKey);
    uint32_t first = 0;
    for (size_t b = 0; b < keys.size(); ++b) {
        NormalBrick& brick = bricks[b];
        uint32_t before = 0;
        for (int w = 0; w < 8; ++w) {
            brick.mask[w] = masks[b * 8 + size_t(w)];
            brick.before[w] = uint16_t(before);
            before += uint32_t(popcount64(brick.mask[w]));
        }
        brick.first = first;
        first += before;
        uint64_t s = normalSlotOf(keys[b], slots - 1);
        while (table[s] != kEmptyNormalKey) s = (s + 1) & (slots - 1);
        table[s] = keys[b];
        brickOf[s] = uint32_t(b);
    }
    VDBVOX_CHECK(first == codes.size(), "internal: normal masks count ", first, " normals, ", codes.size(), " given");
    if (withContours) {
        auto* entries = reinterpret_cast<uint32_t*>(data + codesOffset);
        for (size_t i = 0; i < codes.size(); ++i) entries[i] = uint32_t(codes[i]) | (uint32_t(contours[i]) << 16);
    } else if (!codes.empty()) {
        std::memcpy(data + codesOffset, codes.data(), codes.size() * 2);
    }
    NormalView& v = field->mView;
    v.data = data;
    v.slots = slots;
    v.brickCount = keys.size();
    v.normalCount = codes.size();
    v.bricksOffset = bricksOffset;
    v.codesOffset = codesOffset;
    v.bytes = bytes;
    v.entryBytes = uint32_t(entryBytes);
    v.stamp = newContentStamp();
    if (withContours) {
        auto* bands = reinterpret_cast<BrickBand*>(data + bandsOffset);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, keys.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t b = r.begin(); b != r.end(); ++b) bands[b] = bandOfBrick(v, bricks[b]);
        });
        v.bandsOffset = bandsOffset;
    }
    return field;
}

NormalField::~NormalField()
{
    retireContentStamp(mView.stamp);
}

void NormalField::forEach(const std::function<void(const NormalRecord&)>& fn) const
{
    if (!mView.enabled()) return;
    const std::vector<uint64_t> keyOf = brickKeys(mView);
    const auto* bricks = reinterpret_cast<const NormalBrick*>(mView.data + mView.bricksOffset);
    for (uint64_t b = 0; b < mView.brickCount; ++b) {
        const Coord corner = brickCornerOfKey(keyOf[b]);
        for (uint32_t bit = 0; bit < 512; ++bit) {
            if (((bricks[b].mask[bit >> 6] >> (bit & 63u)) & 1u) == 0) continue;
            const Coord c(corner.x + int32_t(bit & 7), corner.y + int32_t((bit >> 3) & 7),
                          corner.z + int32_t(bit >> 6));
            uint32_t e = 0;
            mView.entryIn(bricks[b], c, e);
            fn(NormalRecord{c, uint16_t(e & 0xFFFFu), uint16_t(e >> 16)});
        }
    }
}

std::vector<NormalRecord> NormalField::records() const
{
    std::vector<NormalRecord> out;
    out.reserve(size_t(count()));
    forEach([&](const NormalRecord& r) { out.push_back(r); });
    return out;
}

std::shared_ptr<const NormalField> NormalField::filtered(const std::function<bool(const Coord&)>& keep) const
{
    std::vector<NormalRecord> kept;
    forEach([&](const NormalRecord& r) {
        if (keep(r.coord)) kept.push_back(r);
    });
    return build(std::move(kept));
}

std::shared_ptr<const NormalField> NormalField::withoutContours() const
{
    std::vector<NormalRecord> all = records();
    for (NormalRecord& r : all) r.contour = kNoContour;
    return build(std::move(all));
}

void NormalField::writeTo(std::vector<uint8_t>& out) const
{
    auto put = [&](const void* p, size_t n) {
        const auto* b = static_cast<const uint8_t*>(p);
        out.insert(out.end(), b, b + n);
    };
    const uint64_t bricks = mView.brickCount, normals = mView.normalCount;
    put(&bricks, 8);
    put(&normals, 8);
    if (!mView.enabled()) return;
    const std::vector<uint64_t> keyOf = brickKeys(mView);
    const auto* stored = reinterpret_cast<const NormalBrick*>(mView.data + mView.bricksOffset);
    const uint8_t* entries = mView.data + mView.codesOffset;
    std::vector<uint16_t> codes, contours;
    for (uint64_t b = 0; b < bricks; ++b) {
        const Coord corner = brickCornerOfKey(keyOf[b]);
        const int32_t xyz[3] = {corner.x / 8, corner.y / 8, corner.z / 8};
        put(xyz, sizeof xyz);
        put(stored[b].mask, sizeof stored[b].mask);
        uint32_t n = 0;
        for (const uint64_t w : stored[b].mask) n += uint32_t(popcount64(w));
        if (!hasContours()) {
            put(entries + size_t(stored[b].first) * 2, size_t(n) * 2);
            continue;
        }
        codes.resize(n);
        contours.resize(n);
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t e;
            std::memcpy(&e, entries + (size_t(stored[b].first) + i) * 4, 4);
            codes[i] = uint16_t(e & 0xFFFFu);
            contours[i] = uint16_t(e >> 16);
        }
        put(codes.data(), size_t(n) * 2);
        put(contours.data(), size_t(n) * 2);
    }
}

void appendNormalSection(std::vector<uint8_t>& out, const NormalField& field)
{
    std::vector<uint8_t> body;
    field.writeTo(body);
    const uint64_t bytes = body.size(), sum = checksum64(body.data(), body.size());
    const char* tag = field.hasContours() ? kContourSectionTag : kSectionTag;
    out.insert(out.end(), tag, tag + sizeof kSectionTag);
    out.insert(out.end(), reinterpret_cast<const uint8_t*>(&bytes), reinterpret_cast<const uint8_t*>(&bytes) + 8);
    out.insert(out.end(), reinterpret_cast<const uint8_t*>(&sum), reinterpret_cast<const uint8_t*>(&sum) + 8);
    out.insert(out.end(), body.begin(), body.end());
}

std::shared_ptr<const NormalField> readNormalSection(BinaryReader& in)
{
    const size_t start = in.offset();
    char tag[sizeof kSectionTag];
    in.read(tag, sizeof tag, "the normal section's tag");
    const bool contours = std::memcmp(tag, kContourSectionTag, sizeof tag) == 0;
    if (!contours && std::memcmp(tag, kSectionTag, sizeof tag) != 0)
        in.fail(start, "expected the normal section (tag VXNORMAL or VXNORMCT)");
    const uint64_t bytes = in.readPod<uint64_t>("the normal section's size");
    const uint64_t sum = in.readPod<uint64_t>("the normal section's checksum");
    if (bytes != in.remaining())
        in.fail(start + 8, detail::concat("normal section announces ", bytes, " bytes but ", in.remaining(),
                                          " follow (file truncated or corrupted)"));
    if (checksum64(in.data() + in.offset(), in.remaining()) != sum)
        in.fail(start + 16, "normal section checksum mismatch: the file is corrupted");
    auto field = NormalField::readFrom(in, contours);
    if (in.remaining() != 0) in.fail(in.offset(), "bytes after the normal section's last brick");
    return field;
}

std::shared_ptr<const NormalField> NormalField::readFrom(BinaryReader& in, bool withContours)
{
    const size_t start = in.offset();
    const uint64_t bricks = in.readPod<uint64_t>("the normal brick count");
    const uint64_t normals = in.readPod<uint64_t>("the normal count");
    // Each brick takes at least 12 + 64 bytes: a count the file cannot hold is refused before allocating.
    if (bricks > in.remaining() / 76)
        in.fail(start, detail::concat("normal section announces ", bricks, " bricks but only ", in.remaining(),
                                      " bytes follow"));
    if (normals > bricks * 512)
        in.fail(start + 8, detail::concat(normals, " normals cannot fit in ", bricks, " bricks"));
    std::vector<uint64_t> keys, masks;
    std::vector<uint16_t> codes, contours;
    keys.reserve(size_t(bricks));
    masks.reserve(size_t(bricks) * 8);
    codes.reserve(size_t(std::min<uint64_t>(normals, in.remaining() / 2)));
    for (uint64_t b = 0; b < bricks; ++b) {
        const size_t at = in.offset();
        int32_t xyz[3];
        in.read(xyz, sizeof xyz, "a normal brick's coordinates");
        for (const int32_t v : xyz)
            if (v < -kMaxBrickAxis - 1 || v > kMaxBrickAxis)
                in.fail(at, detail::concat("normal brick coordinate ", v, " is out of range"));
        const uint64_t key = keyOfBrick(xyz[0], xyz[1], xyz[2]);
        if (!keys.empty() && key <= keys.back())
            in.fail(at, "normal bricks are not in ascending order (the file is corrupted)");
        keys.push_back(key);
        uint64_t mask[8];
        in.read(mask, sizeof mask, "a normal brick's mask");
        uint32_t n = 0;
        for (const uint64_t w : mask) {
            masks.push_back(w);
            n += uint32_t(popcount64(w));
        }
        if (n == 0) in.fail(at + 12, "a normal brick with no normals (the file is corrupted)");
        if (codes.size() + n > normals)
            in.fail(at + 12, detail::concat("normal bricks hold more than the ", normals, " normals announced"));
        const size_t old = codes.size();
        codes.resize(old + n);
        in.read(codes.data() + old, size_t(n) * 2, "a normal brick's codes");
        if (withContours) {
            contours.resize(old + n);
            in.read(contours.data() + old, size_t(n) * 2, "a normal brick's contours");
        }
    }
    if (codes.size() != normals)
        in.fail(start + 8,
                detail::concat("normal section announces ", normals, " normals but its bricks hold ", codes.size()));
    return fromBricks(keys, masks, codes, contours);
}

} // namespace vdbvox
