# Default test suite (ctest -LE benchmark).  Unit tests share one executable so
# CI links once; the CLI tests drive the real vdbvox binary.
include(GoogleTest)
find_package(GTest REQUIRED)

# Third-party test data lives beside the project, read-only (see MANIFEST.md there).
set(VDBVOX_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "shared third-party test data")

vdbvox_add_test(vdbvox_unit_tests
  SOURCES
    unit/test_animation.cpp
    unit/test_backend_conformance.cpp
    unit/test_binary_io.cpp
    unit/test_binvox.cpp
    unit/test_camera.cpp
    unit/test_dense_file.cpp
    unit/test_golden.cpp
    unit/test_image.cpp
    unit/test_procedural.cpp
    unit/test_scene.cpp
    unit/test_skip_grid.cpp
    unit/test_registry.cpp
    unit/test_render.cpp
    unit/test_voxel.cpp
    unit/test_main_backends.cpp
    unit/test_magicavoxel.cpp
    unit/test_mesh.cpp
    unit/test_mesh_export.cpp
    unit/test_octree.cpp
    unit/test_vdb.cpp
    unit/test_voxelizer_reference.cpp
  LIBS vdbvox_core vdbvox_backends vdbvox_octree vdbvox_vdb CGAL::CGAL)

vdbvox_add_test(vdbvox_cli_tests
  SOURCES cli/test_cli.cpp
  LIBS vdbvox_core nlohmann_json::nlohmann_json
  LABELS cli)
target_compile_definitions(vdbvox_cli_tests PRIVATE VDBVOX_EXE="$<TARGET_FILE:vdbvox>"
                                                   VDBVOX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(vdbvox_cli_tests vdbvox)

# GPU tests: their own binary and label; they skip without a CUDA device.
if(VDBVOX_WITH_CUDA)
  vdbvox_add_test(vdbvox_gpu_tests
    SOURCES gpu/test_cuda_render.cpp
    LIBS vdbvox_cuda vdbvox_core
    LABELS gpu)
endif()
add_subdirectory(fuzz)
