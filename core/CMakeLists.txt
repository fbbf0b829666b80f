# vdbvox_core — core types, the volume interface, the dense backend, procedural
# shapes, image I/O and the CPU renderer.  Depends only on GLM, TBB and
# OpenImageIO (the latter privately, in image.cpp).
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
  src/procedural.cpp
  src/progress.cpp
  src/scene.cpp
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

target_link_libraries(vdbvox_core
  PUBLIC glm::glm TBB::tbb Threads::Threads OpenVDB::nanovdb
  PRIVATE vdbvox_core_cgal PkgConfig::OIIO embree nlohmann_json::nlohmann_json vdbvox_warnings)
target_compile_features(vdbvox_core PUBLIC cxx_std_17)
