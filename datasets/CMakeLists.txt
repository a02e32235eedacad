# libzip reads VPR_Tutorial's GT.npz, matio MATLAB dbStruct files (docs/ground-truth.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)

ratvision_add_module(datasets
  SOURCES sequence.cpp image_file.cpp ground_truth.cpp csv.cpp npy.cpp gt_npz.cpp gt_dbstruct.cpp gt_geo.cpp
          synthetic_world.cpp synthetic_map.cpp synthetic_route.cpp
  PUBLIC_DEPS ratvision::common opencv_core opencv_imgproc
  PRIVATE_DEPS opencv_imgcodecs opencv_videoio PkgConfig::LIBZIP PkgConfig::MATIO)
