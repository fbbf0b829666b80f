# vdbvox_formats — voxel file formats that are not backends: .binvox and
# MagicaVoxel .vox, read into any backend and written from any volume.
vdbvox_add_library(vdbvox_formats
  SOURCES
    src/binvox.cpp
    src/magicavoxel.cpp
  PUBLIC vdbvox_volume vdbvox_base)
