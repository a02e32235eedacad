ratvision_add_module(odometry
  SOURCES odometry.cpp
  PUBLIC_DEPS ratvision::datasets ratvision::descriptors ratvision::common opencv_core
  PRIVATE_DEPS opencv_imgproc)
