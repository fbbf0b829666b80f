# vdbvox_vdb — the OpenVDB backend.  OpenVDB headers are confined to the
# sources here (20 s each to compile); the public header hides them.
add_library(vdbvox_vdb STATIC
  src/vdb_import.cpp
  src/vdb_mesh.cpp
  src/vdb_volume.cpp
)
target_include_directories(vdbvox_vdb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vdbvox_vdb PUBLIC vdbvox_core PRIVATE OpenVDB::openvdb vdbvox_warnings)
