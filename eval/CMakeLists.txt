file(GLOB slam_preset_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/slam/*.json)
set(slam_presets_cpp ${CMAKE_CURRENT_BINARY_DIR}/slam_presets_data.cpp)
add_custom_command(
  OUTPUT ${slam_presets_cpp}
  COMMAND ${CMAKE_COMMAND} -DCONFIG_DIR=${PROJECT_SOURCE_DIR}/config/slam -DOUTPUT=${slam_presets_cpp}
          -DNAMESPACE=ratvision::eval -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${slam_preset_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  COMMENT "Embedding config/slam/*.json presets")

ratvision_add_module(eval
  SOURCES metrics.cpp result_files.cpp plots.cpp benchmark.cpp run_folder.cpp trajectory.cpp slam_run.cpp slam_folder.cpp table.cpp table_format.cpp tune.cpp report.cpp
          ${slam_presets_cpp}
  PUBLIC_DEPS ratvision::datasets ratvision::matching ratvision::slam ratvision::common opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs Eigen3::Eigen)
