include(GoogleTest)
# One folder of GoogleTest suites per module; each adds its executables with
# ratvision_add_test().
foreach(dir common datasets synth descriptors ft gabor orb matching eval apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
