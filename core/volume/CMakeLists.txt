# vdbvox_volume — the host volume interface, the backend registry and the
# dense baseline backend (.vxd).
vdbvox_add_library(vdbvox_volume
  SOURCES
    src/dense_volume.cpp
    src/normal_field.cpp
    src/registry.cpp
    src/volume.cpp
  PUBLIC vdbvox_views vdbvox_base)
