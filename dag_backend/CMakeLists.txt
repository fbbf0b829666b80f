# vdbvox_dag — the sparse voxel DAG backend (no third-party dependencies
# beyond TBB): the MX octree's cells with identical subtrees shared and the
# colours compressed apart.  Built from an octree, so it links the octree
# backend; its buffer layout and render view are in core/views (dag_layout.h,
# dag_view.h), so the renderers need nothing of this target.
vdbvox_add_library(vdbvox_dag
  SOURCES
    src/dag_build.cpp
    src/dag_colours.cpp
    src/dag_format.cpp
    src/dag_volume.cpp
  PUBLIC vdbvox_octree vdbvox_volume vdbvox_views vdbvox_base)
