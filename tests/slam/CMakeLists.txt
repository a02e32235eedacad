ratvision_add_test(slam_experience_map_test SOURCES experience_map_test.cpp DEPS ratvision::slam)
ratvision_add_test(slam_cuf_test SOURCES cuf_test.cpp DEPS ratvision::slam)
ratvision_add_test(slam_pose_cells_test SOURCES pose_cells_test.cpp DEPS ratvision::slam)
