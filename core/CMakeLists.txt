# vdbvox_core — core types, the volume interface, the dense backend, procedural
# shapes, image I/O and the CPU renderer.  Depends on GLM, TBB, NanoVDB's
# headers, Embree, CGAL (one object library) and nlohmann-json; OpenImageIO
# only through the image plugin below, loaded when an image file is touched.
add_library(vdbvox_core STATIC
  src/animation.cpp
  src/binary_io.cpp
  src/binvox.cpp
  src/camera.cpp
  src/cpu_renderer.cpp
  src/dense_volume.cpp
  src/embree_renderer.cpp
  src/image.cpp
  src/image_io.cpp
  src/magicavoxel.cpp
  src/mesh_export.cpp
  src/mesh_io.cpp
  src/octree_bricks.cpp
  src/procedural.cpp
  src/progress.cpp
  src/scene.cpp
  src/skip_grid.cpp
  src/start_depth.cpp
  src/registry.cpp
  src/render_settings.cpp
  src/statistics.cpp
  src/system.cpp
  src/transform.cpp
  src/volume.cpp
  src/voxelizer.cpp
)
target_include_directories(vdbvox_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The one translation unit that uses CGAL, compiled apart: CGAL's target adds
# -frounding-math to everything that links it, and that flag costs the render
# kernel and the surface voxelizer their floating-point optimisations.
add_library(vdbvox_core_cgal OBJECT src/solid_voxelizer.cpp)
target_include_directories(vdbvox_core_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vdbvox_core_cgal PRIVATE glm::glm TBB::tbb OpenVDB::nanovdb CGAL::CGAL vdbvox_warnings)
target_compile_features(vdbvox_core_cgal PRIVATE cxx_std_17)

# The image plugin: the only code that links OpenImageIO (whose ~260 shared
# libraries cost every process 0.2 s to load), dlopened by image_io.cpp on
# first use (core/src/image_codec.h).  Built beside the executables in bin/;
# programs elsewhere in the build find it by the path compiled in here.
add_library(vdbvox_image_io MODULE src/image_codec_oiio.cpp)
target_link_libraries(vdbvox_image_io PRIVATE PkgConfig::OIIO vdbvox_warnings)
target_compile_features(vdbvox_image_io PRIVATE cxx_std_17)
set_target_properties(vdbvox_image_io PROPERTIES PREFIX "lib" OUTPUT_NAME vdbvox_image_io
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
add_dependencies(vdbvox_core vdbvox_image_io)
set_source_files_properties(src/image_io.cpp PROPERTIES
  COMPILE_DEFINITIONS "VDBVOX_IMAGE_PLUGIN_BUILD_PATH=\"$<TARGET_FILE:vdbvox_image_io>\"")

target_link_libraries(vdbvox_core
  PUBLIC glm::glm TBB::tbb Threads::Threads OpenVDB::nanovdb ${CMAKE_DL_LIBS}
  PRIVATE vdbvox_core_cgal embree nlohmann_json::nlohmann_json vdbvox_warnings)
target_compile_features(vdbvox_core PUBLIC cxx_std_17)
