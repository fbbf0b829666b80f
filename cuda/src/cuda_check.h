// cuda_check.h — VDBVOX_CUDA_CHECK: every CUDA runtime call checked, with the
// file and line in the error.  Runs on: host; include only from .cu files.
#pragma once

#include "vdbvox/base/error.h"

#include <cuda_runtime_api.h>

#define VDBVOX_CUDA_CHECK(expr)                                                                                        \
    do {                                                                                                               \
        const cudaError_t vdbvoxCudaStatus = (expr);                                                                   \
        if (vdbvoxCudaStatus != cudaSuccess)                                                                           \
            throw ::vdbvox::Error(::vdbvox::detail::concat("CUDA error at ", __FILE__, ":", __LINE__, ": ", #expr,     \
                                                           ": ", cudaGetErrorString(vdbvoxCudaStatus)));               \
    } while (false)
