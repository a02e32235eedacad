include(GoogleTest)
# One folder of GoogleTest suites per module; each adds its executables with
# ratvision_add_test(). RATVISION_SKIP_TEST_DIRS leaves folders out (a list).
set(RATVISION_SKIP_TEST_DIRS "" CACHE STRING "Test folders to leave out")
foreach(dir common datasets synth descriptors ft gabor orb matching odometry slam eval apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST RATVISION_SKIP_TEST_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
