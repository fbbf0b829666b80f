# vdbvox_cuda — the CUDA renderer.  Its public header has no CUDA includes, so
# dependants compile with the host compiler; only the .cu files see nvcc.
find_package(CUDAToolkit REQUIRED)
add_library(vdbvox_cuda STATIC src/cuda_renderer.cu)
target_include_directories(vdbvox_cuda PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Static cudart: binaries run (and report "no device") on machines without the
# CUDA runtime library installed, such as CI.
target_link_libraries(vdbvox_cuda PUBLIC vdbvox_core PRIVATE CUDA::cudart_static)
target_compile_options(vdbvox_cuda PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -Xcudafe --diag_suppress=20012>)
set_target_properties(vdbvox_cuda PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(vdbvox_cuda INTERFACE VDBVOX_HAVE_CUDA=1)
