// voxel.h — the packed 32-bit RGBA voxel value shared by every backend.
//
// Runs on: host and device.  Trivially copyable, thread-safe as a value.
// Layout (the thesis's): red in the most significant byte, alpha in the least:
//   bits 31..24 red, 23..16 green, 15..8 blue, 7..0 alpha.
// A voxel whose alpha is 0 is empty; every backend stores it as the packed
// value 0, so "active" means "alpha > 0" everywhere.
#pragma once

#include "vdbvox/base/platform.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

class Rgba8 {
public:
    VDBVOX_HOSTDEV constexpr Rgba8() = default;
    VDBVOX_HOSTDEV constexpr explicit Rgba8(uint32_t packed) : mPacked(packed) {}
    VDBVOX_HOSTDEV constexpr Rgba8(uint8_t r, uint8_t g, uint8_t b, uint8_t a)
        : mPacked((uint32_t(r) << 24) | (uint32_t(g) << 16) | (uint32_t(b) << 8) | uint32_t(a))
    {}

    /// Builds a voxel from channels in [0,1] (clamped, rounded to nearest).
    VDBVOX_HOSTDEV static Rgba8 fromFloat(float r, float g, float b, float a)
    {
        return Rgba8(toByte(r), toByte(g), toByte(b), toByte(a));
    }

    VDBVOX_HOSTDEV constexpr uint32_t packed() const { return mPacked; }
    VDBVOX_HOSTDEV constexpr uint8_t r() const { return uint8_t(mPacked >> 24); }
    VDBVOX_HOSTDEV constexpr uint8_t g() const { return uint8_t(mPacked >> 16); }
    VDBVOX_HOSTDEV constexpr uint8_t b() const { return uint8_t(mPacked >> 8); }
    VDBVOX_HOSTDEV constexpr uint8_t a() const { return uint8_t(mPacked); }
    VDBVOX_HOSTDEV constexpr bool isEmpty() const { return a() == 0; }

    /// The stored form: all-zero when alpha is zero, so empty voxels compare equal.
    VDBVOX_HOSTDEV constexpr Rgba8 normalized() const { return isEmpty() ? Rgba8() : *this; }

    VDBVOX_HOSTDEV constexpr float rf() const { return r() * (1.0f / 255.0f); }
    VDBVOX_HOSTDEV constexpr float gf() const { return g() * (1.0f / 255.0f); }
    VDBVOX_HOSTDEV constexpr float bf() const { return b() * (1.0f / 255.0f); }
    VDBVOX_HOSTDEV constexpr float af() const { return a() * (1.0f / 255.0f); }

    VDBVOX_HOSTDEV constexpr bool operator==(Rgba8 o) const { return mPacked == o.mPacked; }
    VDBVOX_HOSTDEV constexpr bool operator!=(Rgba8 o) const { return mPacked != o.mPacked; }

private:
    VDBVOX_HOSTDEV static uint8_t toByte(float v)
    {
        v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
        return uint8_t(v * 255.0f + 0.5f);
    }

    uint32_t mPacked = 0;
};

static_assert(sizeof(Rgba8) == 4, "Rgba8 must stay 32 bits: files and device buffers rely on it");
static_assert(std::is_trivially_copyable_v<Rgba8>);

} // namespace vdbvox
