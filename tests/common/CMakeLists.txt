ratvision_add_test(options_test SOURCES options_test.cpp DEPS ratvision::common)
