# vdbvox_cuda — the CUDA renderer.  Its public header has no CUDA includes, so
# dependants compile with the host compiler; only the .cu files see nvcc.  It
# links the render concern (and through it views, image and base) and nothing
# else of ours: no backend, so no OpenVDB, CGAL, Embree or OpenImageIO reaches
# the GPU binaries (tests/architecture checks it).
find_package(CUDAToolkit REQUIRED)
vdbvox_add_library(vdbvox_cuda
  SOURCES src/cuda_renderer.cu
  PUBLIC vdbvox_render vdbvox_views vdbvox_base
  PRIVATE CUDA::cudart_static)
target_compile_options(vdbvox_cuda PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -Xcudafe --diag_suppress=20012>)
# Static cudart: binaries run (and report "no device") on machines without the
# CUDA runtime library installed, such as CI.
set_target_properties(vdbvox_cuda PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(vdbvox_cuda INTERFACE VDBVOX_HAVE_CUDA=1)
