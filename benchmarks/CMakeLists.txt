# The benchmark suite: `ctest -L benchmark` (full sizes), `ctest -L bench-quick`
# (the --quick preset, small sizes; part of the default test run so the
# benchmarks never rot).  Figures: docs/BENCHMARKS.md.

# Every benchmark writes its results as JSON into
# ${VDBVOX_BENCH_RESULTS_DIR}/full (or /quick for the preset), where
# scripts/bench_report.py turns them into docs/BENCHMARKS.md and the plots.
set(VDBVOX_BENCH_RESULTS_DIR "${CMAKE_BINARY_DIR}/bench-results" CACHE PATH "Where benchmarks write their JSON results")
file(MAKE_DIRECTORY "${VDBVOX_BENCH_RESULTS_DIR}/full" "${VDBVOX_BENCH_RESULTS_DIR}/quick")

# vdbvox_register_benchmark(NAME COMMAND ...): the ctest
# entries NAME (label benchmark) and NAME_quick (label bench-quick, the same
# command with --quick), each writing its JSON record.
function(vdbvox_register_benchmark name)
  cmake_parse_arguments(ARG "" "" "COMMAND" ${ARGN})
  set_property(GLOBAL APPEND PROPERTY VDBVOX_BENCHMARKS ${name})
  add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  set_tests_properties(${name} PROPERTIES LABELS benchmark TIMEOUT 1800
                       ENVIRONMENT "VDBVOX_BENCH_RESULTS=${VDBVOX_BENCH_RESULTS_DIR}/full")
  add_test(NAME ${name}_quick COMMAND ${ARG_COMMAND} --quick)
  set_tests_properties(${name}_quick PROPERTIES LABELS bench-quick TIMEOUT 300 FIXTURES_SETUP bench_quick_results
                       ENVIRONMENT "VDBVOX_BENCH_RESULTS=${VDBVOX_BENCH_RESULTS_DIR}/quick")
endfunction()

# vdbvox_add_benchmark(NAME [ARGS ...]): the executable NAME from NAME.cpp and
# its two ctest entries.
function(vdbvox_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "ARGS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vdbvox_backends vdbvox_mesh vdbvox_procedural vdbvox_render vdbvox_render_embree
                        nlohmann_json::nlohmann_json vdbvox_warnings)
  vdbvox_register_benchmark(${name} COMMAND ${name} ${ARG_ARGS})
endfunction()

# Per backend: build, memory, render of one procedural scene.
vdbvox_add_benchmark(bench_backends ARGS --threads 2)
# SPEC Tables 4.3/4.4 on the bunny: voxelize, build, memory, render per resolution.
vdbvox_add_benchmark(bench_bunny ARGS ${VDBVOX_SHARED_DATA_DIR})
# The sparse voxel DAG against the octree and OpenVDB: bits per voxel, build, render (issue 24).
vdbvox_add_benchmark(bench_dag ARGS ${VDBVOX_SHARED_DATA_DIR})
# Dynamic voxels: per-backend edit cost during an animation (use case 12).
vdbvox_add_benchmark(bench_edits ARGS --threads 2)
# SPEC Tables 4.5/4.6: image size x threads, per renderer (experiment E3).
vdbvox_add_benchmark(bench_grid ARGS ${VDBVOX_SHARED_DATA_DIR})
# E5: bytes per voxel per backend for several meshes, surface and solid.
vdbvox_add_benchmark(bench_meshes ARGS ${VDBVOX_SHARED_DATA_DIR})

# E1 / SPEC Table 4.3: voxelize time and voxels vs triangles (CGAL decimations).
vdbvox_add_benchmark(bench_decimation ARGS ${VDBVOX_SHARED_DATA_DIR})
target_link_libraries(bench_decimation PRIVATE CGAL::CGAL)

# E4: CPU vs CUDA (Table 4.8); without a device it records why it skipped.
if(VDBVOX_WITH_CUDA)
  add_executable(bench_gpu bench_gpu.cpp)
  # No backend with a third-party library: it runs in the bare device bundle.
  target_link_libraries(bench_gpu PRIVATE vdbvox_volume vdbvox_octree vdbvox_nanovdb vdbvox_procedural vdbvox_render
                        vdbvox_cuda nlohmann_json::nlohmann_json vdbvox_warnings)
  vdbvox_register_benchmark(bench_gpu COMMAND bench_gpu)
  set_property(TEST bench_gpu bench_gpu_quick APPEND PROPERTY LABELS gpu)
endif()

# Against OpenVDB's own renderer (needs libopenvdb-tools and ../shared/data).
vdbvox_register_benchmark(bench_vdb_render
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_vdb_render.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})
# Voxels against the polygons they came from: compare's PSNR with stored normals (issue 22).
vdbvox_register_benchmark(bench_look
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_look.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})
# A self-shadowed fog volume against vdb_render (issue 22).
vdbvox_register_benchmark(bench_vdb_shadows
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_vdb_shadows.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})
# Against OpenVDB's vdb_tool -mesh2ls: whole-process voxelization (libopenvdb-tools).
vdbvox_register_benchmark(bench_vdb_tool
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_vdb_tool.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})
# Solids by winding number (issue 19), against libigl's fast winding number (PyPI, build/venv-bench).
vdbvox_register_benchmark(bench_winding
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_winding.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})
# Big scenes (issue 23): conversion peak RSS against the file, mapped and read loads.
vdbvox_register_benchmark(bench_big
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_big.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})
# The per-pixel cost image (Fig. 26) and steps per ray, for the report.
vdbvox_register_benchmark(bench_cost_image
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_cost_image.sh $<TARGET_FILE:vdbvox> ${VDBVOX_SHARED_DATA_DIR})

# The report generator on the quick records (label bench-quick, after them):
# every registered benchmark must have left its record, and the report, CSV
# and (where matplotlib is importable) plots must come out of them.
find_program(VDBVOX_REPORT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VDBVOX_REPORT_PYTHON)
  find_program(VDBVOX_REPORT_PYTHON NAMES python3)
endif()
if(VDBVOX_REPORT_PYTHON)
  get_property(_vdbvox_benchmarks GLOBAL PROPERTY VDBVOX_BENCHMARKS)
  string(REPLACE ";" "," _vdbvox_benchmarks "${_vdbvox_benchmarks}")
  add_test(NAME bench_report_quick
           COMMAND ${VDBVOX_REPORT_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/bench_report.py
                   ${VDBVOX_BENCH_RESULTS_DIR}/quick --out ${VDBVOX_BENCH_RESULTS_DIR}/quick/report/BENCHMARKS.md
                   --expect ${_vdbvox_benchmarks})
  set_tests_properties(bench_report_quick PROPERTIES LABELS bench-quick TIMEOUT 120
                       FIXTURES_REQUIRED bench_quick_results)
  # The report's verdicts from records with chosen figures (met / NOT MET /
  # not measured, the E4 table from a GPU record, skipped benchmarks).
  add_test(NAME bench_report_selftest
           COMMAND ${VDBVOX_REPORT_PYTHON} ${PROJECT_SOURCE_DIR}/tests/report/test_bench_report.py)
  set_tests_properties(bench_report_selftest PROPERTIES LABELS bench-quick TIMEOUT 120)
endif()
