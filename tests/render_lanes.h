// render_lanes.h — which copies of the renderer's SIMD lanes
// (core/render/src/packet_march.h) the tests can compare on this CPU: the
// x86-64-v2 (SSE4) copy always, the AVX2 and AVX-512 copies where the CPU
// runs them, with a note for each it cannot.  Runs on: host.
#pragma once

#include "vdbvox/base/system.h"
#include "vdbvox/render/render_settings.h"

#include <cstdio>
#include <string>
#include <vector>

namespace vdbvox::test {

inline std::vector<RaySimd> laneCopiesOfThisCpu()
{
    std::vector<RaySimd> copies = {RaySimd::Sse4};
    if (cpuHasAvx2()) copies.push_back(RaySimd::Avx2);
    else std::printf("note: this CPU has no AVX2; its lanes were not compared\n");
    if (cpuHasAvx512()) copies.push_back(RaySimd::Avx512);
    else std::printf("note: this CPU has no AVX-512 (F, DQ, BW, VL); its lanes were not compared\n");
    return copies;
}

/// The names `--simd` takes for them.
inline std::vector<std::string> laneCopyNamesOfThisCpu()
{
    std::vector<std::string> names;
    for (RaySimd simd : laneCopiesOfThisCpu()) names.push_back(raySimdName(simd));
    return names;
}

} // namespace vdbvox::test
