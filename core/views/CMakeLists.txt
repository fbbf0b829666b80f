# vdbvox_views — the pointer-free render views (host and device, header-only):
# what the renderers traverse, and the octree's buffer layout.  NanoVDB enters
# here as headers alone: not OpenVDB::nanovdb, whose interface drags in
# OpenVDB itself (its defines, Imath, libopenvdb) to every renderer.
find_path(VDBVOX_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h REQUIRED
          DOC "folder holding nanovdb/NanoVDB.h (Debian: libnanovdb-dev)")
add_library(vdbvox_nanovdb_headers INTERFACE)
target_include_directories(vdbvox_nanovdb_headers SYSTEM INTERFACE ${VDBVOX_NANOVDB_INCLUDE_DIR})

vdbvox_add_library(vdbvox_views INTERFACE PUBLIC vdbvox_base vdbvox_nanovdb_headers)
