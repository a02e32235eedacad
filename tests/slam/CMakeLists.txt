ratvision_add_test(slam_cuf_test SOURCES cuf_test.cpp DEPS ratvision::slam)
