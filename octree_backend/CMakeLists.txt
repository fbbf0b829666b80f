# vdbvox_octree — the hand-written MX octree backend (no third-party
# dependencies beyond core): builder, edits, .mxo format and validation.
add_library(vdbvox_octree STATIC
  src/octree_builder.cpp
  src/octree_format.cpp
  src/octree_volume.cpp
)
target_include_directories(vdbvox_octree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vdbvox_octree PUBLIC vdbvox_core PRIVATE vdbvox_warnings)
