ratvision_add_test(slam_pose_cells_test SOURCES pose_cells_test.cpp DEPS ratvision::slam)
