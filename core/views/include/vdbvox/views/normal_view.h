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
// Buffer layout (all little-endian, 8-byte aligned sections):
//   uint64_t keys[slots]        brick keys (packBrickKey), kEmptyKey if free
//   uint32_t brickOf[slots]     brick index of the slot (padded to 8 bytes)
//   NormalBrick bricks[count]   an 8^3 occupancy mask and rank offsets each
//   uint16_t codes[normals]     the normals, brick by brick, in mask order
// `slots` is a power of two at most half full; linear probing from a
// multiplicative hash.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"
#include "vdbvox/base/octahedral.h"
#include "vdbvox/base/platform.h"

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

/// A brick's key: its brick coordinates, 21 bits each with an offset of 2^20
/// (index coordinates within +-2^23, far beyond any grid we build).
VDBVOX_HOSTDEV inline uint64_t packBrickKey(const Coord& voxel)
{
    const uint64_t bx = uint64_t(int64_t(voxel.x >> kNormalBrickLog2) + (int64_t(1) << 20)) & 0x1FFFFFu;
    const uint64_t by = uint64_t(int64_t(voxel.y >> kNormalBrickLog2) + (int64_t(1) << 20)) & 0x1FFFFFu;
    const uint64_t bz = uint64_t(int64_t(voxel.z >> kNormalBrickLog2) + (int64_t(1) << 20)) & 0x1FFFFFu;
    return (bx << 42) | (by << 21) | bz;
}

/// The first probe slot of a key (Fibonacci hashing).
VDBVOX_HOSTDEV inline uint64_t normalSlotOf(uint64_t key, uint64_t slotMask)
{
    return ((key * 0x9E3779B97F4A7C15ull) >> 29) & slotMask;
}

struct NormalView {
    const uint8_t* data = nullptr;
    uint64_t slots = 0; ///< 0: no normals
    uint64_t brickCount = 0;
    uint64_t normalCount = 0;
    uint64_t bricksOffset = 0; ///< byte offset of bricks[] in the buffer
    uint64_t codesOffset = 0;  ///< byte offset of codes[]
    uint64_t bytes = 0;        ///< the whole buffer

    VDBVOX_HOSTDEV bool enabled() const { return slots != 0; }
    VDBVOX_HOSTDEV const void* buffer() const { return data; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return bytes; }
    VDBVOX_HOSTDEV NormalView withBuffer(const void* p) const
    {
        NormalView v = *this;
        v.data = static_cast<const uint8_t*>(p);
        return v;
    }

    /// The voxel's stored code; false where it has none.
    VDBVOX_HOSTDEV bool code(const Coord& c, uint16_t& out) const
    {
        if (slots == 0) return false;
        const uint64_t* keys = reinterpret_cast<const uint64_t*>(data);
        const uint32_t* brickOf = reinterpret_cast<const uint32_t*>(data + slots * 8u);
        const uint64_t key = packBrickKey(c);
        const uint64_t mask = slots - 1;
        for (uint64_t s = normalSlotOf(key, mask), probes = 0; probes < slots; s = (s + 1) & mask, ++probes) {
            const uint64_t k = keys[s];
            if (k == kEmptyNormalKey) return false;
            if (k != key) continue;
            const NormalBrick& b = reinterpret_cast<const NormalBrick*>(data + bricksOffset)[brickOf[s]];
            const uint32_t bit = uint32_t(c.x & 7) | (uint32_t(c.y & 7) << 3) | (uint32_t(c.z & 7) << 6);
            const uint64_t word = b.mask[bit >> 6];
            const uint64_t below = (uint64_t(1) << (bit & 63u)) - 1u;
            if (((word >> (bit & 63u)) & 1u) == 0) return false;
            const uint16_t* codes = reinterpret_cast<const uint16_t*>(data + codesOffset);
            out = codes[b.first + b.before[bit >> 6] + uint32_t(popcount64(word & below))];
            return true;
        }
        return false;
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

} // namespace vdbvox
