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
  target_compile_definitions(${name} PRIVATE
    VDBVOX_SHARED_DATA_DIR="${VDBVOX_SHARED_DATA_DIR}"
    VDBVOX_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()
