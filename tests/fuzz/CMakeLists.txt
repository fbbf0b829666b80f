# Fuzz targets for every loader we own (docs/RELIABILITY.md).
#
# With VDBVOX_FUZZ (clang; the "asan" preset): libFuzzer executables fuzz_<t>;
#   ctest label fuzz-smoke (default run): 4 s each from the seeds;
#   ctest label fuzz (opt-in, ctest -L '^fuzz$'): 60 s each.
# Without it (the GCC release build): replay executables that run every seed
# and every regression file once (label fuzz-smoke).
# Regression inputs (crashes found and fixed) live in tests/data/fuzz/<t>/.
# vdb: OpenVDB's reader behind our containment (vdb_contained_read.h): a
# damaged file must come back as a vdbvox::Error, never a crash of ours.
set(VDBVOX_FUZZ_TARGETS obj mtl ply off stl mxo svdag vxd binvox vox scene vdb)
set(VDBVOX_FUZZ_SECONDS 60 CACHE STRING "seconds per target for the fuzz label")
set(_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(_regressions ${PROJECT_SOURCE_DIR}/tests/data/fuzz)

add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE vdbvox_volume vdbvox_formats vdbvox_mesh vdbvox_procedural vdbvox_octree
                      vdbvox_dag vdbvox_vdb vdbvox_warnings)
add_test(NAME fuzz_make_seeds COMMAND fuzz_make_seeds ${_seeds} ${VDBVOX_SHARED_DATA_DIR})
set_tests_properties(fuzz_make_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS fuzz-smoke)

foreach(t IN LISTS VDBVOX_FUZZ_TARGETS)
  file(MAKE_DIRECTORY ${_regressions}/${t})
  if(VDBVOX_FUZZ)
    add_executable(fuzz_${t} fuzz_target.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    # libFuzzer writes what it finds into the first folder only: the build's.
    set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${t})
    file(MAKE_DIRECTORY ${_corpus})
    set(_args -rss_limit_mb=2048 -timeout=20 -max_len=65536 -print_final_stats=1
              -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash-${t}-)
    add_test(NAME fuzz_smoke_${t}
             COMMAND fuzz_${t} ${_args} -max_total_time=4 ${_corpus} ${_seeds}/${t} ${_regressions}/${t})
    set_tests_properties(fuzz_smoke_${t} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz-smoke TIMEOUT 120)
    add_test(NAME fuzz_${t}
             COMMAND fuzz_${t} ${_args} -max_total_time=${VDBVOX_FUZZ_SECONDS} ${_corpus} ${_seeds}/${t}
                     ${_regressions}/${t})
    set_tests_properties(fuzz_${t} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz TIMEOUT 900)
  else()
    add_executable(fuzz_${t} fuzz_target.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${t} COMMAND fuzz_${t} ${_seeds}/${t} ${_regressions}/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz-smoke TIMEOUT 300)
  endif()
  target_compile_definitions(fuzz_${t} PRIVATE VDBVOX_FUZZ_TARGET="${t}")
  target_link_libraries(fuzz_${t} PRIVATE vdbvox_volume vdbvox_formats vdbvox_mesh vdbvox_procedural vdbvox_render
                        vdbvox_octree vdbvox_dag vdbvox_warnings)
  if(t STREQUAL "vdb")
    target_link_libraries(fuzz_${t} PRIVATE vdbvox_vdb)
    target_compile_definitions(fuzz_${t} PRIVATE VDBVOX_FUZZ_VDB)
  endif()
endforeach()
