ratvision_add_module(odometry
  SOURCES odometry.cpp visual_odometry.cpp odometry_sources.cpp
  PUBLIC_DEPS ratvision::datasets ratvision::descriptors ratvision::common opencv_core
  PRIVATE_DEPS opencv_imgproc)
