# vdbvox_procedural — procedural shapes, palettes, CSG scenes, scene files and
# --shape specs, their generation into any backend, and animation edits.
# nlohmann-json is private: only scene_file.cpp parses JSON.
vdbvox_add_library(vdbvox_procedural
  SOURCES
    src/animation.cpp
    src/generate.cpp
    src/palette.cpp
    src/scene_file.cpp
    src/scene_node.cpp
    src/shape_spec.cpp
    src/shapes.cpp
  PUBLIC vdbvox_volume vdbvox_base
  PRIVATE nlohmann_json::nlohmann_json)
