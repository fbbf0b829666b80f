# Default test suite (ctest -LE benchmark).  Unit tests share one executable so
# CI links once; the CLI tests drive the real vdbvox binary.
include(GoogleTest)
find_package(GTest REQUIRED)

# Third-party test data lives beside the project, read-only (see MANIFEST.md there).
set(VDBVOX_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "shared third-party test data")

# tests/unit mirrors the concerns: unit/<concern>/test_<file>.cpp tests
# core/<concern>/src/<file>.cpp (octree/ and vdb/ the two backends).
vdbvox_add_test(vdbvox_unit_tests
  SOURCES
    unit/main.cpp
    unit/base/test_binary_io.cpp
    unit/base/test_coord.cpp
    unit/base/test_memory_budget.cpp
    unit/base/test_morton.cpp
    unit/base/test_octahedral.cpp
    unit/base/test_radix_sort.cpp
    unit/base/test_transform.cpp
    unit/base/test_voxel.cpp
    unit/views/test_brick_band.cpp
    unit/volume/test_backend_conformance.cpp
    unit/volume/test_dense_file.cpp
    unit/volume/test_normal_field.cpp
    unit/volume/test_registry.cpp
    unit/formats/test_binvox.cpp
    unit/formats/test_magicavoxel.cpp
    unit/image/test_image.cpp
    unit/mesh/test_mesh_export.cpp
    unit/mesh/test_mesh_io.cpp
    unit/mesh/test_solid_voxelizer.cpp
    unit/mesh/test_voxelizer.cpp
    unit/mesh/test_voxelizer_reference.cpp
    unit/mesh/test_winding_number.cpp
    unit/procedural/test_animation.cpp
    unit/procedural/test_scene.cpp
    unit/procedural/test_shapes.cpp
    unit/render/test_camera.cpp
    unit/render/test_cpu_renderer.cpp
    unit/render/test_golden.cpp
    unit/render/test_supersample.cpp
    unit/render/accel/test_acceleration_cache.cpp
    unit/render/accel/test_brick_normals.cpp
    unit/render/accel/test_light_clearance.cpp
    unit/render/accel/test_octree_acceleration.cpp
    unit/render/accel/test_nanovdb_acceleration.cpp
    unit/render/accel/test_skip_grid.cpp
    unit/render/accel/test_start_depth.cpp
    unit/render/embree/test_embree_renderer.cpp
    unit/dag/test_dag.cpp
    unit/octree/test_octree.cpp
    unit/octree/test_octree_file.cpp
    unit/vdb/test_vdb.cpp
    unit/vdb/test_nanovdb_grid.cpp
    unit/vdb/test_vdb_import.cpp
  LIBS vdbvox_backends vdbvox_volume vdbvox_formats vdbvox_image vdbvox_mesh vdbvox_procedural vdbvox_render
       vdbvox_render_accel vdbvox_render_embree vdbvox_octree vdbvox_dag vdbvox_vdb vdbvox_nanovdb CGAL::CGAL)

# Debian's interpreter: the one Debian's python3-openvdb is built for.
find_program(VDBVOX_PYTHON_SYSTEM NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VDBVOX_PYTHON_SYSTEM)
  find_program(VDBVOX_PYTHON_SYSTEM NAMES python3 REQUIRED)
endif()

vdbvox_add_test(vdbvox_cli_tests
  SOURCES
    cli/test_cli.cpp
    cli/test_cli_batch.cpp
    cli/test_cli_bad_input.cpp
    cli/test_cli_formats.cpp
    cli/test_cli_no_lost_data.cpp
    cli/test_cli_results.cpp
    cli/test_cli_solid.cpp
    cli/test_flag_rules.cpp
    cli/test_view_server.cpp
  LIBS vdbvox_viewer vdbvox_frontend vdbvox_backends vdbvox_image vdbvox_mesh vdbvox_render vdbvox_procedural vdbvox_octree
       PkgConfig::VDBVOX_HTTPLIB CLI11::CLI11 nlohmann_json::nlohmann_json
  LABELS cli)
target_compile_definitions(vdbvox_cli_tests PRIVATE VDBVOX_EXE="$<TARGET_FILE:vdbvox>"
                                                   VDBVOX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vdbvox_build_before(vdbvox_cli_tests vdbvox)

# Real clients read our files: OpenVDB's own Python module (python3-openvdb).
# Skipped (exit 77) where it is not installed.
add_test(NAME client_openvdb_python
         COMMAND ${VDBVOX_PYTHON_SYSTEM} ${PROJECT_SOURCE_DIR}/tests/clients/test_openvdb_client.py $<TARGET_FILE:vdbvox>)
set_tests_properties(client_openvdb_python PROPERTIES LABELS cli TIMEOUT 120 SKIP_RETURN_CODE 77)
# Damaged Blosc .vdb files written by the same module: vdbvox refuses, never crashes.
add_test(NAME client_damaged_vdb
         COMMAND ${VDBVOX_PYTHON_SYSTEM} ${PROJECT_SOURCE_DIR}/tests/clients/test_damaged_vdb.py $<TARGET_FILE:vdbvox>)
set_tests_properties(client_damaged_vdb PROPERTIES LABELS cli TIMEOUT 300 SKIP_RETURN_CODE 77)

# GPU tests: their own binary and label; they skip without a CUDA device.
if(VDBVOX_WITH_CUDA)
  vdbvox_add_test(vdbvox_gpu_tests
    SOURCES gpu/test_cuda_render.cpp
    LIBS vdbvox_cuda vdbvox_render vdbvox_views vdbvox_base
    LABELS gpu)
endif()
# The target graph stays as docs/ARCHITECTURE.md draws it: no forbidden edge,
# GPU binaries free of backends and heavy libraries, docs/architecture.dot current.
add_test(NAME architecture_graph
         COMMAND ${VDBVOX_PYTHON_SYSTEM} ${PROJECT_SOURCE_DIR}/scripts/architecture.py check ${CMAKE_BINARY_DIR})
set_tests_properties(architecture_graph PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "VDBVOX_CMAKE=${CMAKE_COMMAND}")

add_subdirectory(fuzz)
