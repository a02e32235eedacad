ratvision_add_test(descriptors_test SOURCES intensity_profile_test.cpp preprocess_test.cpp presets_test.cpp config_errors_test.cpp matching_keys_test.cpp
  DEPS ratvision::descriptors ratvision::datasets)
ratvision_add_test(config_fuzz_test SOURCES config_fuzz_test.cpp DEPS ratvision::descriptors)
target_compile_definitions(config_fuzz_test PRIVATE RATVISION_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
