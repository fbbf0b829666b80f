# vdbvox_octree — the hand-written MX octree backend (no third-party
# dependencies): builder, buffered edits, .mxo format and validation.  Its
# buffer layout and render view are in core/views (octree_layout.h,
# octree_view.h), so the renderers need nothing of this target.
vdbvox_add_library(vdbvox_octree
  SOURCES
    src/octree_builder.cpp
    src/octree_format.cpp
    src/octree_volume.cpp
  PUBLIC vdbvox_volume vdbvox_views vdbvox_base)
