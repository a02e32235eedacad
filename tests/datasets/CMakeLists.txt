ratvision_add_test(datasets_test SOURCES sequence_test.cpp ground_truth_test.cpp
  DEPS ratvision::datasets opencv_imgcodecs opencv_videoio)
