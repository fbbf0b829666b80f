# The benchmark suite: `ctest -L benchmark` (full sizes), `ctest -L bench-quick`
# (the --quick preset, small sizes; part of the default test run so the
# benchmarks never rot).  Figures: docs/BENCHMARKS.md.

# vdbvox_add_benchmark(NAME [ARGS ...]): the executable NAME from NAME.cpp,
# the ctest entry NAME (label benchmark) and NAME_quick (label bench-quick).
function(vdbvox_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "ARGS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vdbvox_backends vdbvox_warnings)
  add_test(NAME ${name} COMMAND ${name} ${ARG_ARGS})
  set_tests_properties(${name} PROPERTIES LABELS benchmark TIMEOUT 1800)
  add_test(NAME ${name}_quick COMMAND ${name} ${ARG_ARGS} --quick)
  set_tests_properties(${name}_quick PROPERTIES LABELS bench-quick TIMEOUT 300)
endfunction()

# Per backend: build, memory, render of one procedural scene.
vdbvox_add_benchmark(bench_backends ARGS --threads 2)
# SPEC Tables 4.3/4.4 on the bunny: voxelize, build, memory, render per resolution.
vdbvox_add_benchmark(bench_bunny ARGS ${VDBVOX_SHARED_DATA_DIR})
# Dynamic voxels: per-backend edit cost during an animation (use case 12).
vdbvox_add_benchmark(bench_edits ARGS --threads 2)
# SPEC Tables 4.5/4.6: image size x threads, per renderer (experiment E3).
vdbvox_add_benchmark(bench_grid ARGS ${VDBVOX_SHARED_DATA_DIR})
# E5: bytes per voxel per backend for several meshes, surface and solid.
vdbvox_add_benchmark(bench_meshes ARGS ${VDBVOX_SHARED_DATA_DIR})

# E1 / SPEC Table 4.3: voxelize time and voxels vs triangles (CGAL decimations).
vdbvox_add_benchmark(bench_decimation ARGS ${VDBVOX_SHARED_DATA_DIR})
target_link_libraries(bench_decimation PRIVATE CGAL::CGAL)

if(VDBVOX_WITH_CUDA)
  add_executable(bench_gpu bench_gpu.cpp)
  target_link_libraries(bench_gpu PRIVATE vdbvox_backends vdbvox_cuda vdbvox_warnings)
  add_test(NAME bench_gpu COMMAND bench_gpu)
  set_tests_properties(bench_gpu PROPERTIES LABELS "benchmark;gpu" TIMEOUT 1800)
endif()

# Against OpenVDB's own renderer (needs libopenvdb-tools and ../shared/data).
add_test(NAME bench_vdb_render
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_vdb_render.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR} 512)
set_tests_properties(bench_vdb_render PROPERTIES LABELS benchmark TIMEOUT 900)

# Against OpenVDB's vdb_tool -mesh2ls: whole-process voxelization (libopenvdb-tools).
add_test(NAME bench_vdb_tool
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_vdb_tool.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR} 512)
set_tests_properties(bench_vdb_tool PROPERTIES LABELS benchmark TIMEOUT 900)
