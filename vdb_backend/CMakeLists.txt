# vdbvox_vdb — the OpenVDB backend: VdbVolume, .vdb/.nvdb files, foreign-grid
# import and the isosurface export.  The only target that links OpenVDB; its
# headers are confined to the sources here (20 s each to compile), the
# public headers hide them.
vdbvox_add_library(vdbvox_vdb
  SOURCES
    src/vdb_contained_read.cpp
    src/vdb_import.cpp
    src/vdb_mesh.cpp
    src/vdb_volume.cpp
  PUBLIC vdbvox_volume vdbvox_mesh vdbvox_base
  PRIVATE OpenVDB::openvdb)

add_subdirectory(nanovdb)
