ratvision_add_test(cli_test SOURCES cli_test.cpp DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_compile_definitions(cli_test PRIVATE RATVISION_EXE="$<TARGET_FILE:ratvision>")
add_dependencies(cli_test ratvision)
