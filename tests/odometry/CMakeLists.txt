ratvision_add_test(odometry_test
  SOURCES visual_odometry_test.cpp dead_reckoning_test.cpp odometry_sources_test.cpp
  DEPS ratvision::odometry ratvision::datasets)
