# vdbvox_nanovdb — NanoVDB grids of any volume built by NanoVDB's header-only
# GridBuilder: the NanoVDB view without OpenVDB, for programs that run where
# OpenVDB is not installed (the GPU benchmark in the device bundle).
vdbvox_add_library(vdbvox_nanovdb
  SOURCES src/nanovdb_grid.cpp
  PUBLIC vdbvox_views vdbvox_base
  PRIVATE vdbvox_volume)
