ratvision_add_module(matching
  SOURCES store.cpp template_store.cpp local_view.cpp sad_kernels.cpp sad_avx2.cpp
          feature_store.cpp feature_matching.cpp flann_lsh.cpp
  PUBLIC_DEPS ratvision::descriptors
  PRIVATE_DEPS opencv_features2d opencv_calib3d opencv_flann)
# Only the kernel file uses AVX2; it is called after a run-time CPU check.
set_source_files_properties(sad_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
