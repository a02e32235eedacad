ratvision_add_test(matching_test SOURCES template_store_test.cpp sad_kernels_test.cpp local_view_test.cpp
  store_test.cpp fast_path_test.cpp
  DEPS ratvision::matching)
ratvision_add_test(matching_shift_limit_test SOURCES shift_limit_test.cpp DEPS ratvision::matching)
ratvision_add_test(matching_agreement_test SOURCES agreement_test.cpp
  DEPS ratvision::matching ratvision::datasets)
ratvision_add_test(matching_sequence_test SOURCES sequence_test.cpp DEPS ratvision::matching)
