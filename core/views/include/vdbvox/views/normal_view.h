// views/normal_view.h — the stored-normal lookup the render kernels use: one
// voxel's 16-bit octahedral normal (base/octahedral.h), if it has one.
//
// Runs on: host and device.  Trivially copyable; one base pointer to the
// buffer NormalField (volume/normal_field.h) builds; the CUDA renderer binds
// it to its device copy with withBuffer().  A default-constructed view holds
// no normals and every lookup misses.
//
// Why a structure of its own and not a channel inside each backend: a render
// looks a normal up once per shaded hit (not per step), by the voxel the walk
// reported.  A lookup independent of the backend's walk gives every backend,
// LOD aside, the same normal for the same voxel bit for bit (the parity the
// conformance tests demand), costs one hash probe and one popcount, and the
// uniform cells of the octree or the tiles of OpenVDB still merge wherever a
// voxel has no normal (solid interiors).  docs/ARCHITECTURE.md has the
// comparison.
//
// Contours (after Laine & Karras 2010, "Efficient Sparse Voxel Octrees"):
// beside its normal a voxel may carry the slab lo <= n . (x - centre) <= hi
// that holds every piece of its triangles inside its cube (measured along
// the octahedron point m of the normal's code, which needs no square root).  A conservative
// voxelization keeps voxels the surface only grazes, up to a voxel in front
// of it; a first-hit ray that crosses such a voxel without crossing its slab
// passes on (render_kernel.h, SurfaceHitVisitor), so the picture's
// silhouettes and the occlusion edges inside them fall where the polygons'
// do.  A slab is 16 bits: lo and hi as bytes, 0..255 spanning the cube's
// -0.5..+0.5 along m, rounded outwards (never culls a ray that meets the
// surface).  kNoContour is the whole cube: no culling.  Per brick, the
// union of its voxels' slab pieces lies in a band (views/brick_band.h),
// computed as the field is built and kept beside the bricks: contour walks
// skip to it and leave the brick past it, instead of passing voxel by voxel.
//
// Buffer layout (all little-endian, 8-byte aligned sections):
//   uint64_t keys[slots]        brick keys (packBrickKey), kEmptyKey if free
//   uint32_t brickOf[slots]     brick index of the slot (padded to 8 bytes)
//   NormalBrick bricks[count]   an 8^3 occupancy mask and rank offsets each
//   entries[normals]            brick by brick, in mask order: uint16_t
//                               octahedral codes, or, when the field carries
//                               contours (entryBytes 4), uint32_t code |
//                               contour << 16 — one load for both
//   BrickBand bands[count]      with contours only: each brick's band
//                               (views/brick_band.h), derived on build
// `slots` is a power of two at most half full; linear probing from
// normalSlotOf (splitmix64's finaliser of the key).
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/base/platform.h"
#include "vdbvox/views/brick_band.h"

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// One 8x8x8 brick of the lookup: which voxels have a normal and where their
/// codes start.  Bit (x + 8y + 64z) % 64 of word (x + 8y + 64z) / 64 is the
/// voxel at brick offset (x, y, z).
struct NormalBrick {
    uint64_t mask[8];
    uint32_t first;     ///< index in codes[] of the brick's first normal
    uint16_t before[8]; ///< normals in the words before word w
    uint32_t reserved;  ///< zero; keeps the struct a multiple of 8 bytes
};
static_assert(sizeof(NormalBrick) == 88, "NormalBrick is part of the buffer layout");

constexpr int kNormalBrickLog2 = 3;

constexpr uint64_t kEmptyNormalKey = ~uint64_t(0);

/// The contour of a voxel whose slab is the whole cube (culls nothing).
constexpr uint16_t kNoContour = 0xFF00;

/// The slab [lo, hi] of `contour` in units of m . (x - centre), m the
/// voxel's octahedron point (octahedronPoint of its code: |m|_1 = 1, so the
/// cube spans exactly -0.5..0.5 along it), widened by a rounding allowance.
VDBVOX_HOSTDEV inline void decodeContour(uint16_t contour, float& lo, float& hi)
{
    const float slack = 2e-3f; // >= 1e-3 voxels: float rounding of the ray points it is compared with
    lo = float(contour & 0xFFu) * (1.0f / 255.0f) - 0.5f - slack;
    hi = float(contour >> 8) * (1.0f / 255.0f) - 0.5f + slack;
}

/// The contour of the slab lo <= m . (x - centre) <= hi (m: the octahedron
/// point of the voxel's code), rounded outwards to whole steps.
inline uint16_t encodeContour(double lo, double hi)
{
    if (!(lo <= hi)) return kNoContour;
    auto level = [](double d, bool up) {
        const double q = (d + 0.5) * 255.0;
        const double r = up ? std::ceil(q) : std::floor(q);
        return uint32_t(r < 0.0 ? 0.0 : (r > 255.0 ? 255.0 : r));
    };
    return uint16_t(level(lo, false) | (level(hi, true) << 8));
}

/// A brick's key: its brick coordinates, 21 bits each with an offset of 2^20
/// (index coordinates within +-2^23, far beyond any grid we build).
VDBVOX_HOSTDEV inline uint64_t packBrickKey(const Coord& voxel)
{
    const uint64_t bx = uint64_t(int64_t(voxel.x >> kNormalBrickLog2) + (int64_t(1) << 20)) & 0x1FFFFFu;
    const uint64_t by = uint64_t(int64_t(voxel.y >> kNormalBrickLog2) + (int64_t(1) << 20)) & 0x1FFFFFu;
    const uint64_t bz = uint64_t(int64_t(voxel.z >> kNormalBrickLog2) + (int64_t(1) << 20)) & 0x1FFFFFu;
    return (bx << 42) | (by << 21) | bz;
}

/// One axis of a brick key: the 21 bits at its bottom, less the offset.
VDBVOX_HOSTDEV inline int32_t unpackBrickAxis(uint64_t bits)
{
    return int32_t(int64_t(bits & 0x1FFFFFu) - (int64_t(1) << 20));
}

/// The corner voxel of the brick whose key is `key` (packBrickKey's inverse).
VDBVOX_HOSTDEV inline Coord brickCornerOfKey(uint64_t key)
{
    constexpr int32_t side = int32_t(1) << kNormalBrickLog2; // times, not <<: the axes may be negative
    return Coord(unpackBrickAxis(key >> 42) * side, unpackBrickAxis(key >> 21) * side, unpackBrickAxis(key) * side);
}

/// The first probe slot of a key: the key through splitmix64's finaliser,
/// whose low bits depend on every bit of the key.  (A multiplicative hash
/// read from bits 29 up, as before, never saw x at bits 42..62: every brick
/// of a row along x shared one home slot, and a sphere shell's lookups read
/// 5.2 slots on average, 1.4 now; test_normal_field.cpp.)  Only the in-memory table
/// depends on it; files hold the bricks, and the table is rebuilt on load.
VDBVOX_HOSTDEV inline uint64_t normalSlotOf(uint64_t key, uint64_t slotMask)
{
    uint64_t h = key;
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
    return (h ^ (h >> 31)) & slotMask;
}

struct NormalView {
    const uint8_t* data = nullptr;
    uint64_t slots = 0; ///< 0: no normals
    uint64_t brickCount = 0;
    uint64_t normalCount = 0;
    uint64_t bricksOffset = 0; ///< byte offset of bricks[] in the buffer
    uint64_t codesOffset = 0;  ///< byte offset of entries[]
    uint64_t bandsOffset = 0;  ///< byte offset of bands[]; 0: none (no contours)
    uint64_t bytes = 0;        ///< the whole buffer
    uint32_t entryBytes = 2;   ///< 2: codes only; 4: code | contour << 16
    /// The field's content stamp (base/content_stamp.h): what the renderer
    /// derives from these normals is kept under it; 0: never kept.
    uint64_t stamp = 0;

    VDBVOX_HOSTDEV bool hasContours() const { return entryBytes == 4; }

    VDBVOX_HOSTDEV bool enabled() const { return slots != 0; }
    VDBVOX_HOSTDEV const void* buffer() const { return data; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return bytes; }
    VDBVOX_HOSTDEV NormalView withBuffer(const void* p) const
    {
        NormalView v = *this;
        v.data = static_cast<const uint8_t*>(p);
        return v;
    }

    /// The brick holding voxel c, or null where no voxel near it has a normal.
    VDBVOX_HOSTDEV const NormalBrick* brick(const Coord& c) const
    {
        if (slots == 0) return nullptr;
        const uint64_t* keys = reinterpret_cast<const uint64_t*>(data);
        const uint32_t* brickOf = reinterpret_cast<const uint32_t*>(data + slots * 8u);
        const uint64_t key = packBrickKey(c);
        const uint64_t mask = slots - 1;
        for (uint64_t s = normalSlotOf(key, mask), probes = 0; probes < slots; s = (s + 1) & mask, ++probes) {
            const uint64_t k = keys[s];
            if (k == kEmptyNormalKey) return nullptr;
            if (k == key) return brickAt(brickOf[s]);
        }
        return nullptr;
    }

    /// Slot s of the table (s < slots): its brick key (kEmptyNormalKey when
    /// free) and the index of its brick — every brick once, in no order.
    VDBVOX_HOSTDEV uint64_t slotKey(uint64_t s) const { return reinterpret_cast<const uint64_t*>(data)[s]; }
    VDBVOX_HOSTDEV uint32_t slotBrick(uint64_t s) const
    {
        return reinterpret_cast<const uint32_t*>(data + slots * 8u)[s];
    }

    /// Brick i of the buffer's brick array (i < brickCount).
    VDBVOX_HOSTDEV const NormalBrick* brickAt(uint64_t i) const
    {
        return reinterpret_cast<const NormalBrick*>(data + bricksOffset) + i;
    }

    /// The band of brick i's own voxels (views/brick_band.h), or null
    /// without contours.
    VDBVOX_HOSTDEV const BrickBand* bandAt(uint64_t i) const
    {
        return bandsOffset ? reinterpret_cast<const BrickBand*>(data + bandsOffset) + i : nullptr;
    }

    /// Voxel c's entry in brick b (its brick): the code in the low 16 bits,
    /// the contour (kNoContour without contours) in the high 16; false where
    /// the voxel has no normal.
    VDBVOX_HOSTDEV bool entryIn(const NormalBrick& b, const Coord& c, uint32_t& out) const
    {
        const uint32_t bit = uint32_t(c.x & 7) | (uint32_t(c.y & 7) << 3) | (uint32_t(c.z & 7) << 6);
        const uint64_t word = b.mask[bit >> 6];
        if (((word >> (bit & 63u)) & 1u) == 0) return false;
        const uint64_t below = (uint64_t(1) << (bit & 63u)) - 1u;
        const uint32_t i = b.first + b.before[bit >> 6] + uint32_t(popcount64(word & below));
        if (entryBytes == 4) {
            out = reinterpret_cast<const uint32_t*>(data + codesOffset)[i];
        } else {
            out = uint32_t(reinterpret_cast<const uint16_t*>(data + codesOffset)[i]) | (uint32_t(kNoContour) << 16);
        }
        return true;
    }

    /// Voxel c's entry (see entryIn); false where it has none.
    VDBVOX_HOSTDEV bool entry(const Coord& c, uint32_t& out) const
    {
        const NormalBrick* b = brick(c);
        return b && entryIn(*b, c, out);
    }

    /// The voxel's stored code; false where it has none.
    VDBVOX_HOSTDEV bool code(const Coord& c, uint16_t& out) const
    {
        uint32_t e;
        if (!entry(c, e)) return false;
        out = uint16_t(e & 0xFFFFu);
        return true;
    }

    /// The voxel's stored unit normal; false where it has none.
    VDBVOX_HOSTDEV bool normal(const Coord& c, Vec3& out) const
    {
        uint16_t k;
        if (!code(c, k)) return false;
        out = decodeOctahedral(k);
        return true;
    }
};
static_assert(std::is_trivially_copyable_v<NormalView>);

/// The last brick a sequence of lookups found.  Neighbouring rays meet
/// neighbouring voxels, mostly in one 8^3 brick: a renderer keeps one cursor
/// per tile (per thread) and pays the hash probe once per brick, not per voxel.
struct NormalCursor {
    uint64_t key = kEmptyNormalKey;
    const NormalBrick* brick = nullptr;

    /// Voxel c's entry (NormalView::entryIn) through the cursor's brick.
    VDBVOX_HOSTDEV bool entry(const NormalView& view, const Coord& c, uint32_t& out)
    {
        const uint64_t k = packBrickKey(c);
        if (k != key) {
            key = k;
            brick = view.brick(c);
        }
        return brick && view.entryIn(*brick, c, out);
    }
};

} // namespace vdbvox
