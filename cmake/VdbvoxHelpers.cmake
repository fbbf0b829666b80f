# Helper functions shared by every folder's CMakeLists.txt.

# An INTERFACE target carrying the project's warning flags; linked PRIVATE by
# every target of ours so third-party headers are not affected (they are
# included as SYSTEM by their imported targets).
function(vdbvox_warnings_target name)
  add_library(${name} INTERFACE)
  if(MSVC)
    target_compile_options(${name} INTERFACE $<$<COMPILE_LANGUAGE:CXX>:/W4 /permissive->)
  else()
    target_compile_options(${name} INTERFACE
      $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                -Woverloaded-virtual -Wcast-align>)
  endif()
endfunction()

# vdbvox_add_test(NAME SOURCES ... [LIBS ...] [LABELS ...])
# One GoogleTest executable; each TEST becomes its own ctest entry.
function(vdbvox_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main vdbvox_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  vdbvox_glue_code(${name})
  target_compile_definitions(${name} PRIVATE
    VDBVOX_SHARED_DATA_DIR="${VDBVOX_SHARED_DATA_DIR}"
    VDBVOX_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

# vdbvox_add_library(NAME [INTERFACE] [SOURCES ...] [PUBLIC ...] [PRIVATE ...])
# One concern's target: a static library (or a header-only INTERFACE one)
# whose public headers are include/vdbvox/<concern>/ beside its CMakeLists.
# Each target exports only its own include folder, so a file can include a
# concern's headers only if its target links that concern: the include graph
# cannot drift from the link graph (tests/architecture checks both).
function(vdbvox_add_library name)
  cmake_parse_arguments(ARG "INTERFACE" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  if(ARG_INTERFACE)
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC})
    target_compile_features(${name} INTERFACE cxx_std_17)
    return()
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} vdbvox_warnings)
  target_compile_features(${name} PUBLIC cxx_std_17)
endfunction()

# vdbvox_build_before(TARGET DEPENDENCY): DEPENDENCY is built before TARGET
# (add_dependencies) without being linked.  `cmake --graphviz` draws such an
# edge like a link, so each one is recorded in the build folder
# (vdbvox-order-only-edges.txt, written at the end of the configure step) for
# scripts/architecture.py, which leaves them out of the link graph.
function(vdbvox_build_before target dependency)
  add_dependencies(${target} ${dependency})
  set_property(GLOBAL APPEND PROPERTY VDBVOX_ORDER_ONLY_EDGES "${target} ${dependency}")
endfunction()

# vdbvox_glue_code(TARGET): the target's own code is glue — option parsing,
# test assertions, calls into the libraries — whose hot loops all live in the
# libraries it links (compiled as the build type says).  In optimised builds
# it is compiled with -O1: most of a CLI11- or GoogleTest-heavy file's compile
# time is optimising their inline code, and at -O1 a clean build on 2 cores
# stays within its budget.  Results are the same: without -ffast-math no
# optimisation level changes a floating-point result.
function(vdbvox_glue_code target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CONFIG:Release>>:-O1>)
  endif()
endfunction()
