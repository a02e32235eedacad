include(GoogleTest)
# One folder of GoogleTest suites per module; each adds its executables with
# ratvision_add_test(). RATVISION_SKIP_TEST_DIRS leaves folders out (a list).
set(RATVISION_SKIP_TEST_DIRS "" CACHE STRING "Test folders to leave out")

# One precompiled header shared by every test executable (ratvision_add_test
# reuses it): parsing GoogleTest and OpenCV's core took about a third of each
# test file's compile. Same flags and definitions as the tests themselves.
# Off by default: GCC 12 loses the system-header status of what a PCH holds,
# so libstdc++'s false -Warray-bounds in tests/datasets/csv_test.cpp fails
# the -O3 -Werror build. scripts/test-sanitizers turns it on, where those
# flow-analysis warnings are not errors (cmake/RatVisionHelpers.cmake).
option(RATVISION_TEST_PCH "Precompile the headers the test files share" OFF)
if(RATVISION_TEST_PCH)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp CONTENT "// The precompiled header's own file.\n")
  add_library(ratvision_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp)
  target_link_libraries(ratvision_test_pch PRIVATE GTest::gtest GTest::gtest_main opencv_core)
  target_include_directories(ratvision_test_pch PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(ratvision_test_pch PRIVATE
      RATVISION_SHARED_DATA="${RATVISION_SHARED_DATA}"
      RATVISION_BINARY_DIR="${PROJECT_BINARY_DIR}")
  ratvision_set_warnings(ratvision_test_pch)
  target_precompile_headers(ratvision_test_pch PRIVATE
      <gtest/gtest.h> <opencv2/core.hpp>
      <algorithm> <cmath> <cstdint> <filesystem> <fstream> <map> <random> <set> <sstream> <string> <vector>)
endif()

foreach(dir common datasets synth descriptors ft gabor orb matching odometry slam eval apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST RATVISION_SKIP_TEST_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
