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
# The AVX-512 lanes in cpu_renderer.cpp have fused multiply-adds at hand; the
# walk must round a * b + c twice, as the scalar walk does (packet_march.h).
set_source_files_properties(src/cpu_renderer.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
