ratvision_add_test(gabor_grid_test SOURCES gabor_grid_test.cpp DEPS ratvision::descriptors ratvision::datasets)
