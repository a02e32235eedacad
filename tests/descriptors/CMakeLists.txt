ratvision_add_test(descriptors_test SOURCES intensity_profile_test.cpp presets_test.cpp
  DEPS ratvision::descriptors)
