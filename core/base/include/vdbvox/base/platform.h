// platform.h — compiler and host/device portability macros.
//
// Runs on: host and device (header-only, no dependencies).
// VDBVOX_HOSTDEV marks functions callable from both CPU code and CUDA kernels;
// it is the only place in the project that spells __host__ __device__.
#pragma once

#if defined(__CUDACC__)
#define VDBVOX_HOSTDEV __host__ __device__
#define VDBVOX_DEVICE_CODE 1
#else
#define VDBVOX_HOSTDEV
#define VDBVOX_DEVICE_CODE 0
#endif

#if defined(__CUDACC__)
#define VDBVOX_FORCEINLINE __forceinline__
#elif defined(_MSC_VER)
#define VDBVOX_FORCEINLINE __forceinline
#elif defined(__GNUC__) || defined(__clang__)
#define VDBVOX_FORCEINLINE inline __attribute__((always_inline))
#else
#define VDBVOX_FORCEINLINE inline
#endif

// Debug-only check usable on the device: compiled out in release builds.
#if !defined(NDEBUG) && !defined(__CUDA_ARCH__)
#include <cassert>
#define VDBVOX_DCHECK(cond) assert(cond)
#else
#define VDBVOX_DCHECK(cond) ((void)0)
#endif

#include <cstdint>
#if defined(_MSC_VER) && !defined(__CUDA_ARCH__)
#include <intrin.h>
#endif

namespace vdbvox {

/// Number of set bits, on host and device.
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE int popcount64(uint64_t v)
{
#if defined(__CUDA_ARCH__)
    return __popcll(v);
#elif defined(_MSC_VER)
    return int(__popcnt64(v));
#else
    return __builtin_popcountll(v);
#endif
}

/// Number of significant bits of v (0 for 0): the index of the highest set bit + 1.
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE int bitWidth32(uint32_t v)
{
    if (v == 0) return 0;
#if defined(__CUDA_ARCH__)
    return 32 - __clz(v);
#elif defined(_MSC_VER)
    unsigned long index;
    _BitScanReverse(&index, v);
    return int(index) + 1;
#else
    return 32 - __builtin_clz(v);
#endif
}

} // namespace vdbvox
