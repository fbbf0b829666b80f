# vdbvox_image — linear float RGBA images, their comparison, and image files
# through a plugin: the one module that links OpenImageIO (whose ~260 shared
# libraries would cost every process 0.2 s to load) is dlopened by
# image_io.cpp on first use (src/image_codec.h).  The plugin is built beside
# the executables in bin/; programs elsewhere in the build find it by the
# path compiled in here.
vdbvox_add_library(vdbvox_image
  SOURCES
    src/compare.cpp
    src/image.cpp
    src/image_io.cpp
  PUBLIC vdbvox_base
  PRIVATE ${CMAKE_DL_LIBS})

add_library(vdbvox_image_oiio MODULE src/image_codec_oiio.cpp)
target_link_libraries(vdbvox_image_oiio PRIVATE PkgConfig::OIIO vdbvox_warnings)
target_compile_features(vdbvox_image_oiio PRIVATE cxx_std_17)
set_target_properties(vdbvox_image_oiio PROPERTIES PREFIX "lib" OUTPUT_NAME vdbvox_image_io
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
vdbvox_build_before(vdbvox_image vdbvox_image_oiio)
set_source_files_properties(src/image_io.cpp PROPERTIES
  COMPILE_DEFINITIONS "VDBVOX_IMAGE_PLUGIN_BUILD_PATH=\"$<TARGET_FILE:vdbvox_image_oiio>\"")
