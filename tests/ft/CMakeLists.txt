ratvision_add_test(ft_profile_test SOURCES ft_profile_test.cpp DEPS ratvision::descriptors opencv_imgproc)
