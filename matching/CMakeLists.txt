ratvision_add_module(matching
  SOURCES store.cpp template_store.cpp local_view.cpp sequence.cpp sad_kernels.cpp sad_avx2.cpp sad_avx512.cpp
          feature_store.cpp feature_matching.cpp flann_lsh.cpp
  PUBLIC_DEPS ratvision::descriptors
  PRIVATE_DEPS opencv_features2d opencv_calib3d opencv_flann)
# Only the kernel files use AVX2 / AVX-512; each is called after a run-time
# CPU check (matching/sad_kernels.h).
set_source_files_properties(sad_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(sad_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw")
# sqrt without errno (its argument is never negative there) so that the
# contrast enhancement's square roots vectorise; the results are the same.
set_source_files_properties(sequence.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
