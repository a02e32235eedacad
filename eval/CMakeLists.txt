ratvision_add_module(eval
  SOURCES metrics.cpp result_files.cpp plots.cpp benchmark.cpp run_folder.cpp trajectory.cpp
  PUBLIC_DEPS ratvision::datasets ratvision::matching ratvision::common opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs Eigen3::Eigen)
