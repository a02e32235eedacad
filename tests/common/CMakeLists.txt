ratvision_add_test(options_test SOURCES options_test.cpp DEPS ratvision::common)
ratvision_add_test(file_io_test SOURCES file_io_test.cpp DEPS ratvision::common)
ratvision_add_test(shared_data_test SOURCES shared_data_test.cpp DEPS ratvision::common)
ratvision_add_test(parallel_test SOURCES parallel_test.cpp DEPS ratvision::common)
