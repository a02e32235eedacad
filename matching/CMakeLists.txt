ratvision_add_module(matching
  SOURCES template_store.cpp local_view.cpp sad_kernels.cpp sad_avx2.cpp
  PUBLIC_DEPS ratvision::descriptors)
# Only the kernel file uses AVX2; it is called after a run-time CPU check.
set_source_files_properties(sad_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
