ratvision_add_test(slam_experience_map_test SOURCES experience_map_test.cpp DEPS ratvision::slam)
