# The vdbvox executable: one file per subcommand, on top of every backend.
add_executable(vdbvox
  backends.cpp
  cli_util.cpp
  cmd_demo.cpp
  cmd_generate.cpp
  cmd_info.cpp
  cmd_render.cpp
  main.cpp
  render_options.cpp
)
target_link_libraries(vdbvox PRIVATE vdbvox_core CLI11::CLI11 nlohmann_json::nlohmann_json vdbvox_warnings)
set_target_properties(vdbvox PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
