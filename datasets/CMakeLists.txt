ratvision_add_module(datasets
  SOURCES sequence.cpp image_file.cpp ground_truth.cpp csv.cpp synthetic_world.cpp synthetic_map.cpp synthetic_route.cpp
  PUBLIC_DEPS ratvision::common opencv_core opencv_imgproc
  PRIVATE_DEPS opencv_imgcodecs opencv_videoio)
