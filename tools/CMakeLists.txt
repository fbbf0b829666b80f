# vdbvox_backends: the registration of every linked backend and file format
# (shared with the tests and benchmarks).  vdbvox: the executable, one file
# per subcommand; the only target that sees every concern.
add_library(vdbvox_backends STATIC backends.cpp)
target_include_directories(vdbvox_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vdbvox_backends
  PUBLIC vdbvox_volume vdbvox_formats vdbvox_octree vdbvox_vdb
  PRIVATE vdbvox_warnings)

add_executable(vdbvox
  cli_util.cpp
  cmd_convert.cpp
  cmd_animate.cpp
  cmd_compare.cpp
  cmd_demo.cpp
  cmd_generate.cpp
  cmd_info.cpp
  cmd_render.cpp
  flag_rules.cpp
  main.cpp
  mesh_input.cpp
  render_options.cpp
  scene_options.cpp
)
target_link_libraries(vdbvox PRIVATE
  vdbvox_backends vdbvox_volume vdbvox_formats vdbvox_image vdbvox_mesh vdbvox_procedural
  vdbvox_render vdbvox_render_embree vdbvox_octree vdbvox_vdb
  CLI11::CLI11 nlohmann_json::nlohmann_json vdbvox_warnings)
set_target_properties(vdbvox PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
vdbvox_glue_code(vdbvox)
if(VDBVOX_WITH_CUDA)
  target_link_libraries(vdbvox PRIVATE vdbvox_cuda)
endif()
