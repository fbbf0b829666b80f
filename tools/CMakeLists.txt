# tools/ — the front ends and what they share.
#
# vdbvox_backends: the registration of every linked backend and file format
# (shared with the tests and benchmarks).  vdbvox_frontend: what every front
# end does the same way — option sets and their value syntaxes, a mesh
# voxelized into a backend, a volume written to a file, a render on the
# device asked for, and the messages of each — linked by the vdbvox
# executable and the Python module (python/), so one input and one set of
# options give the same voxels, bytes and pixels from both.  vdbvox: the
# executable, one file per subcommand.
add_library(vdbvox_backends STATIC backends.cpp)
target_include_directories(vdbvox_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vdbvox_backends
  PUBLIC vdbvox_volume vdbvox_formats vdbvox_octree vdbvox_dag vdbvox_vdb
  PRIVATE vdbvox_warnings)

add_library(vdbvox_frontend STATIC
  batch_jobs.cpp
  cli_util.cpp
  flag_rules.cpp
  mesh_input.cpp
  render_options.cpp
  scene_options.cpp
  volume_output.cpp
)
target_include_directories(vdbvox_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vdbvox_frontend
  PUBLIC vdbvox_backends vdbvox_volume vdbvox_mesh vdbvox_procedural vdbvox_render vdbvox_render_embree
         vdbvox_octree vdbvox_dag vdbvox_vdb CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE vdbvox_warnings)
vdbvox_glue_code(vdbvox_frontend)
if(VDBVOX_WITH_CUDA)
  target_link_libraries(vdbvox_frontend PUBLIC vdbvox_cuda)
endif()

# vdbvox_viewer: `vdbvox view`'s request handlers and HTTP server
# (cpp-httplib: Debian builds it as a shared library, whose pkg-config file
# carries the defines its ABI was built with) and the frame encoder
# (libjpeg-turbo): only the executable and its tests link it, so neither
# reaches the Python module.
find_package(PkgConfig REQUIRED)
pkg_check_modules(VDBVOX_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_path(VDBVOX_TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED DOC "folder holding turbojpeg.h (Debian: libturbojpeg0-dev)")
find_library(VDBVOX_TURBOJPEG_LIBRARY turbojpeg REQUIRED)
add_library(vdbvox_turbojpeg INTERFACE)
target_include_directories(vdbvox_turbojpeg SYSTEM INTERFACE ${VDBVOX_TURBOJPEG_INCLUDE_DIR})
target_link_libraries(vdbvox_turbojpeg INTERFACE ${VDBVOX_TURBOJPEG_LIBRARY})
set(_viewer_page ${CMAKE_CURRENT_SOURCE_DIR}/viewer/page/index.html)
set(_viewer_page_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
add_custom_command(OUTPUT ${_viewer_page_cpp}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${_viewer_page} -DOUTPUT=${_viewer_page_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed_page.cmake
  DEPENDS ${_viewer_page} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed_page.cmake
  COMMENT "Embedding the viewer page")
add_library(vdbvox_viewer STATIC viewer/view_server.cpp viewer/jpeg_encoder.cpp ${_viewer_page_cpp})
target_include_directories(vdbvox_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
target_link_libraries(vdbvox_viewer
  PUBLIC vdbvox_frontend vdbvox_volume vdbvox_render vdbvox_render_embree
  PRIVATE vdbvox_image vdbvox_turbojpeg PkgConfig::VDBVOX_HTTPLIB nlohmann_json::nlohmann_json
          Threads::Threads
          vdbvox_warnings)

add_executable(vdbvox
  cmd_batch.cpp
  cmd_convert.cpp
  cmd_animate.cpp
  cmd_compare.cpp
  cmd_demo.cpp
  cmd_generate.cpp
  cmd_info.cpp
  cmd_render.cpp
  cmd_view.cpp
  main.cpp
)
target_link_libraries(vdbvox PRIVATE
  vdbvox_viewer vdbvox_frontend vdbvox_backends vdbvox_volume vdbvox_formats vdbvox_image vdbvox_mesh vdbvox_procedural
  vdbvox_render vdbvox_render_embree vdbvox_octree vdbvox_dag vdbvox_vdb
  CLI11::CLI11 nlohmann_json::nlohmann_json vdbvox_warnings)
set_target_properties(vdbvox PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
vdbvox_glue_code(vdbvox)
if(VDBVOX_WITH_CUDA)
  target_link_libraries(vdbvox PRIVATE vdbvox_cuda)
endif()
