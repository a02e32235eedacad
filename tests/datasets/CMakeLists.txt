ratvision_add_test(datasets_test
  SOURCES sequence_test.cpp ground_truth_test.cpp csv_test.cpp image_file_test.cpp fuzz_test.cpp
          npz_test.cpp dbstruct_test.cpp gt_geo_test.cpp
  DEPS ratvision::datasets opencv_imgcodecs opencv_videoio PkgConfig::LIBZIP PkgConfig::MATIO)

# scripts/vprbench-to-csv (python3 + numpy): skipped (77) without numpy, except under CI.
add_test(NAME vprbench_to_csv
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/vprbench_to_csv_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/vprbench_to_csv)
set_tests_properties(vprbench_to_csv PROPERTIES SKIP_RETURN_CODE 77)
