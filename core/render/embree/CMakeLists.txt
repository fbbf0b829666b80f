# vdbvox_render_embree — the polygon baseline: the source mesh ray-traced by
# Embree 3 under the voxel renderer's camera, lights and shading.  The only
# target that links Embree.
vdbvox_add_library(vdbvox_render_embree
  SOURCES src/embree_renderer.cpp
  PUBLIC vdbvox_render vdbvox_mesh vdbvox_base
  PRIVATE embree)
