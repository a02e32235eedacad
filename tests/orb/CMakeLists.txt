ratvision_add_test(orb_test SOURCES feature_matching_test.cpp feature_store_test.cpp flann_lsh_test.cpp orb_test.cpp
  DEPS ratvision::matching ratvision::datasets opencv_core)
