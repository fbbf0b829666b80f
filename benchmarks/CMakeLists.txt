# The benchmark suite: `ctest -L benchmark` (full sizes), `ctest -L bench-quick`
# (the --quick preset, small sizes; part of the default test run so the
# benchmarks never rot).  Figures: docs/BENCHMARKS.md.
add_executable(bench_backends bench_backends.cpp)
target_link_libraries(bench_backends PRIVATE vdbvox_backends vdbvox_warnings)

add_test(NAME bench_backends COMMAND bench_backends --threads 2)
set_tests_properties(bench_backends PROPERTIES LABELS benchmark TIMEOUT 1800)
add_test(NAME bench_backends_quick COMMAND bench_backends --quick --threads 2)
set_tests_properties(bench_backends_quick PROPERTIES LABELS bench-quick TIMEOUT 300)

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

add_executable(bench_bunny bench_bunny.cpp)
target_link_libraries(bench_bunny PRIVATE vdbvox_backends vdbvox_warnings)
add_test(NAME bench_bunny COMMAND bench_bunny ${VDBVOX_SHARED_DATA_DIR})
set_tests_properties(bench_bunny PROPERTIES LABELS benchmark TIMEOUT 1800)
add_test(NAME bench_bunny_quick COMMAND bench_bunny ${VDBVOX_SHARED_DATA_DIR} --quick)
set_tests_properties(bench_bunny_quick PROPERTIES LABELS bench-quick TIMEOUT 300)

# Dynamic voxels: per-backend edit cost during an animation (use case 12).
add_executable(bench_edits bench_edits.cpp)
target_link_libraries(bench_edits PRIVATE vdbvox_backends vdbvox_warnings)
add_test(NAME bench_edits COMMAND bench_edits --threads 2)
set_tests_properties(bench_edits PROPERTIES LABELS benchmark TIMEOUT 900)
add_test(NAME bench_edits_quick COMMAND bench_edits --quick --threads 2)
set_tests_properties(bench_edits_quick PROPERTIES LABELS bench-quick TIMEOUT 300)

# SPEC Tables 4.5/4.6: image size x threads, per renderer (experiment E3).
add_executable(bench_grid bench_grid.cpp)
target_link_libraries(bench_grid PRIVATE vdbvox_backends vdbvox_warnings)
add_test(NAME bench_grid COMMAND bench_grid ${VDBVOX_SHARED_DATA_DIR})
set_tests_properties(bench_grid PROPERTIES LABELS benchmark TIMEOUT 1800)
add_test(NAME bench_grid_quick COMMAND bench_grid ${VDBVOX_SHARED_DATA_DIR} --quick)
set_tests_properties(bench_grid_quick PROPERTIES LABELS bench-quick TIMEOUT 300)

# E5: bytes per voxel per backend for several meshes, surface and solid.
add_executable(bench_meshes bench_meshes.cpp)
target_link_libraries(bench_meshes PRIVATE vdbvox_backends vdbvox_warnings)
add_test(NAME bench_meshes COMMAND bench_meshes ${VDBVOX_SHARED_DATA_DIR})
set_tests_properties(bench_meshes PROPERTIES LABELS benchmark TIMEOUT 1800)
add_test(NAME bench_meshes_quick COMMAND bench_meshes ${VDBVOX_SHARED_DATA_DIR} --quick)
set_tests_properties(bench_meshes_quick PROPERTIES LABELS bench-quick TIMEOUT 300)
