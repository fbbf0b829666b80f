# core/ — one folder and one target per concern (docs/ARCHITECTURE.md, "Where
# things live").  Listed bottom-up: each concern links only those above it in
# this list, and a third-party library enters only the target that needs it.
add_subdirectory(base)          # vdbvox_base: GLM, TBB, Threads
add_subdirectory(views)         # vdbvox_views (header-only): + NanoVDB's headers
add_subdirectory(volume)        # vdbvox_volume
add_subdirectory(formats)       # vdbvox_formats
add_subdirectory(image)         # vdbvox_image (+ the OpenImageIO plugin module)
add_subdirectory(mesh)          # vdbvox_mesh (+ vdbvox_mesh_solid: CGAL)
add_subdirectory(procedural)    # vdbvox_procedural: nlohmann-json
add_subdirectory(render/accel)  # vdbvox_render_accel
add_subdirectory(render)        # vdbvox_render
add_subdirectory(render/embree) # vdbvox_render_embree: Embree
