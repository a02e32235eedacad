ratvision_add_module(slam
  SOURCES backend.cpp pose_cells.cpp cuf.cpp experience_map.cpp
  PUBLIC_DEPS ratvision::matching ratvision::odometry ratvision::common opencv_core Eigen3::Eigen)
