file(GLOB preset_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/*.json)
set(presets_cpp ${CMAKE_CURRENT_BINARY_DIR}/presets_data.cpp)
add_custom_command(
  OUTPUT ${presets_cpp}
  COMMAND ${CMAKE_COMMAND} -DCONFIG_DIR=${PROJECT_SOURCE_DIR}/config -DOUTPUT=${presets_cpp}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${preset_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  COMMENT "Embedding config/*.json presets")

ratvision_add_module(descriptors
  SOURCES
    descriptor.cpp preprocess.cpp profile.cpp presets.cpp ${presets_cpp}
    intensity_profile.cpp
    ft_profile.cpp
    gabor_grid.cpp
    orb.cpp
  PUBLIC_DEPS ratvision::common opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_features2d)
