# vdbvox_mesh — triangle meshes: readers and writers, the closed-mesh check,
# the surface voxelizer, the solid voxelizer (exact parity; winding numbers
# with orientation repair) and voxel -> mesh export.
#
# The solid voxelizer is the one translation unit that uses CGAL, compiled as
# its own object library: CGAL's target adds -frounding-math to everything
# that links it, and that flag costs the surface voxelizer its
# floating-point optimisations.
add_library(vdbvox_mesh_solid OBJECT src/solid_voxelizer.cpp)
target_include_directories(vdbvox_mesh_solid PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vdbvox_mesh_solid PRIVATE vdbvox_volume vdbvox_base CGAL::CGAL vdbvox_warnings)
target_compile_features(vdbvox_mesh_solid PRIVATE cxx_std_17)

vdbvox_add_library(vdbvox_mesh
  SOURCES
    src/closed_mesh.cpp
    src/mesh_export.cpp
    src/mesh_io.cpp
    src/mesh_writer.cpp
    src/orientation.cpp
    src/point_cloud.cpp
    src/solid_runs.cpp
    src/voxelizer.cpp
    src/winding_fill.cpp
    src/winding_number.cpp
    src/winding_solid.cpp
  PUBLIC vdbvox_volume vdbvox_base
  PRIVATE vdbvox_mesh_solid vdbvox_image)
