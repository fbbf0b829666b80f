# vdbvox — sparse voxel toolkit: mesh/procedural -> voxels -> backends -> renderers.
#
# One target per concern (core/<concern>/), explicit source lists, one arrow
# direction: tools -> (vdb_backend, octree_backend, cuda) -> core concerns,
# and inside core from render down to base (core/CMakeLists.txt).  The graph
# is checked by tests/architecture and drawn in docs/architecture.svg.
cmake_minimum_required(VERSION 3.22)

project(vdbvox VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Sparse voxel toolkit with OpenVDB, MX octree and dense backends")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(VdbvoxHelpers)

option(VDBVOX_BUILD_TESTS "Build the GoogleTest suite (ctest)" ON)
option(VDBVOX_BUILD_BENCHMARKS "Build the benchmark suite (ctest -L benchmark)" ON)
# Reliability builds (CMakePresets.json "asan"; scripts/sanitize.sh):
# ASan + UBSan on everything of ours, and libFuzzer targets (clang only).
option(VDBVOX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VDBVOX_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
# The Python module (python/): `import vdbvox`.  Needs nanobind importable by
# Python_EXECUTABLE; `pip install .` (pyproject.toml) turns it on, and so does
# scripts/test.sh with the virtual environment it makes in build/venv.
option(VDBVOX_WITH_PYTHON "Build the Python extension module (python/; needs nanobind)" OFF)

# CUDA is optional: the project builds and passes its tests without it.
include(CheckLanguage)
if(NOT DEFINED CMAKE_CUDA_COMPILER AND NOT DEFINED ENV{CUDACXX}
   AND EXISTS /usr/local/cuda/bin/nvcc)
  set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc CACHE FILEPATH "CUDA compiler")
endif()
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  set(_vdbvox_cuda_default ON)
else()
  set(_vdbvox_cuda_default OFF)
endif()
option(VDBVOX_WITH_CUDA "Build the CUDA renderer (needs nvcc, not a GPU)" ${_vdbvox_cuda_default})

if(VDBVOX_WITH_CUDA)
  # Must be set before enable_language(CUDA): CMake 3.25's own default predates
  # CUDA 13, which dropped every architecture below sm_75.  90 = H100/H200
  # machine code; 75-virtual = PTX that any newer GPU can JIT.
  set(CMAKE_CUDA_ARCHITECTURES "90-real;75-virtual" CACHE STRING "CUDA architectures")
  if(NOT CMAKE_CUDA_HOST_COMPILER)
    set(CMAKE_CUDA_HOST_COMPILER "${CMAKE_CXX_COMPILER}" CACHE FILEPATH "CUDA host compiler")
  endif()
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
endif()

# ccache when present and no launcher was chosen (scripts/setup.sh chooses
# one; `pip install .` does not, and a second install should not recompile).
if(NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(VDBVOX_CCACHE ccache)
  if(VDBVOX_CCACHE)
    set(CMAKE_C_COMPILER_LAUNCHER ${VDBVOX_CCACHE})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${VDBVOX_CCACHE})
  endif()
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every static library of ours may end up inside the Python extension module
# (a shared object), so all code is position-independent, always: a build
# folder does not rebuild everything when the module is switched on.  GCC's
# -fno-semantic-interposition keeps the cross-function inlining that -fPIC
# would otherwise give up (nothing of ours is meant to be interposed).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-semantic-interposition>)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# --- third-party packages (all Debian 12) ------------------------------------
# Found once here; each is linked only by the target named beside it.
find_package(Threads REQUIRED)               # vdbvox_base
find_package(TBB REQUIRED)                   # vdbvox_base
find_package(glm REQUIRED)                   # vdbvox_base
find_package(CLI11 REQUIRED)                 # the vdbvox executable
find_package(nlohmann_json 3 REQUIRED)       # vdbvox_procedural (scene files), tools, benchmarks
# OpenImageIO's CMake config hard-codes OpenCV paths; pkg-config works.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)  # the image plugin module only
# OpenVDB ships only a Find module, outside CMake's default search path.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED COMPONENTS openvdb)  # vdbvox_vdb only
# CGAL 5 is header-only; its exact predicates decide the solid voxelizer's ties.
find_package(CGAL REQUIRED)                  # vdbvox_mesh_solid only
find_package(embree 3 REQUIRED)              # vdbvox_render_embree only

vdbvox_warnings_target(vdbvox_warnings)
# x86-64-v2 (SSE4.2 + POPCNT, every x86-64 CPU since about 2009): the octree's
# child lookup is one popcount, which baseline x86-64 turns into a libgcc call.
set(VDBVOX_ARCH_FLAGS "" CACHE STRING "Extra CPU flags for host code (default: -march=x86-64-v2 on x86-64)")
if(NOT VDBVOX_ARCH_FLAGS AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(VDBVOX_ARCH_FLAGS "-march=x86-64-v2")
endif()
if(VDBVOX_ARCH_FLAGS)
  separate_arguments(_vdbvox_arch UNIX_COMMAND "${VDBVOX_ARCH_FLAGS}")
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:${_vdbvox_arch}>")
  if(VDBVOX_WITH_CUDA)
    add_compile_options("$<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=${VDBVOX_ARCH_FLAGS}>")
  endif()
endif()

if(VDBVOX_SANITIZE)
  # Every finding fails the test that hit it; frame pointers for readable stacks.
  set(_vdbvox_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    list(APPEND _vdbvox_san -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/cmake/sanitizer-ignorelist.txt)
  endif()
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:${_vdbvox_san}>")
  add_link_options(-fsanitize=address,undefined)
endif()
if(VDBVOX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VDBVOX_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++, "
                        "or use the 'asan' preset")
  endif()
  # Coverage feedback in all our code; only the fuzz executables link the driver.
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:-fsanitize=fuzzer-no-link>")
endif()

# Executables record only the shared libraries they use (a GPU test that never
# writes an image does not need OpenImageIO), which keeps the bundle that
# scripts/device-check.sh carries to a bare GPU machine small.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  add_link_options(LINKER:--as-needed)
endif()

add_subdirectory(core)
add_subdirectory(vdb_backend)
add_subdirectory(octree_backend)
add_subdirectory(dag_backend)
if(VDBVOX_WITH_CUDA)
  add_subdirectory(cuda)
endif()
add_subdirectory(tools)

if(VDBVOX_BUILD_TESTS OR VDBVOX_BUILD_BENCHMARKS)
  enable_testing()
endif()
if(VDBVOX_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(VDBVOX_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(VDBVOX_WITH_PYTHON)
  add_subdirectory(python)
endif()

# The build-order-only edges, for scripts/architecture.py (see vdbvox_build_before).
get_property(_vdbvox_order_only GLOBAL PROPERTY VDBVOX_ORDER_ONLY_EDGES)
string(REPLACE ";" "\n" _vdbvox_order_only "${_vdbvox_order_only}")
file(WRITE ${CMAKE_BINARY_DIR}/vdbvox-order-only-edges.txt "${_vdbvox_order_only}\n")

message(STATUS "vdbvox ${PROJECT_VERSION}: CUDA=${VDBVOX_WITH_CUDA} tests=${VDBVOX_BUILD_TESTS} "
               "benchmarks=${VDBVOX_BUILD_BENCHMARKS} type=${CMAKE_BUILD_TYPE}")
