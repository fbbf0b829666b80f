# vdbvox_render_accel — the render acceleration derived from a view
# (skip grid, start-depth map, the octree's bricks and cube table) and the
# customisation point through which a view offers it.  Views and base only:
# it sits below the renderers, CPU and CUDA alike.
vdbvox_add_library(vdbvox_render_accel
  SOURCES
    src/acceleration_cache.cpp
    src/brick_normals.cpp
    src/dag_acceleration.cpp
    src/light_clearance.cpp
    src/nanovdb_acceleration.cpp
    src/octree_acceleration.cpp
    src/skip_grid.cpp
    src/start_depth.cpp
  PUBLIC vdbvox_views vdbvox_base)
