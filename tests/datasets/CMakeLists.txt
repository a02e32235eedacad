ratvision_add_test(datasets_test
  SOURCES sequence_test.cpp ground_truth_test.cpp csv_test.cpp image_file_test.cpp fuzz_test.cpp
          npz_test.cpp dbstruct_test.cpp gt_geo_test.cpp
  DEPS ratvision::datasets opencv_imgcodecs opencv_videoio PkgConfig::LIBZIP PkgConfig::MATIO)
