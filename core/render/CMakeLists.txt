# vdbvox_render — the renderer: camera, light, settings and results, the
# frame parameters, the one kernel body (render_kernel.h, host and device),
# the CPU renderer, default framing and the cost heatmap.  It renders views,
# never volumes, so it links no backend; the CUDA renderer (cuda/) builds on it.
vdbvox_add_library(vdbvox_render
  SOURCES
    src/camera.cpp
    src/cpu_renderer.cpp
    src/frame_params.cpp
    src/framing.cpp
    src/heatmap.cpp
    src/render_settings.cpp
    src/supersample.cpp
  PUBLIC vdbvox_views vdbvox_image vdbvox_base
  PRIVATE vdbvox_render_accel)
