ratvision_add_test(cli_test SOURCES cli_test.cpp DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_compile_definitions(cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
add_dependencies(cli_test ratvision)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR})

ratvision_add_test(output_safety_test SOURCES output_safety_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(output_safety_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(output_safety_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(output_safety_test ratvision)

ratvision_add_test(bad_input_test SOURCES bad_input_test.cpp DEPS opencv_core opencv_imgcodecs)
target_compile_definitions(bad_input_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(bad_input_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(bad_input_test ratvision)

ratvision_add_test(slam_cli_test SOURCES slam_cli_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(slam_cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(slam_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(slam_cli_test ratvision)

ratvision_add_test(table_cli_test SOURCES table_cli_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(table_cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(table_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(table_cli_test ratvision)

ratvision_add_test(tune_cli_test SOURCES tune_cli_test.cpp DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_compile_definitions(tune_cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(tune_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(tune_cli_test ratvision)

ratvision_add_test(report_cli_test SOURCES report_cli_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(report_cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(report_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(report_cli_test ratvision)

ratvision_add_test(report_browser_test SOURCES report_browser_test.cpp DEPS opencv_core opencv_imgcodecs)
target_compile_definitions(report_browser_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(report_browser_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(report_browser_test ratvision)

ratvision_add_test(gt_formats_cli_test SOURCES gt_formats_cli_test.cpp
  DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::LIBZIP PkgConfig::MATIO)
target_compile_definitions(gt_formats_cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(gt_formats_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(gt_formats_cli_test ratvision)

ratvision_add_test(output_file_test SOURCES output_file_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(output_file_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(output_file_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(output_file_test ratvision)

ratvision_add_test(sequence_cli_test SOURCES sequence_cli_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(sequence_cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
target_include_directories(sequence_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(sequence_cli_test ratvision)
