cmake_minimum_required(VERSION 3.22)
project(RatVision VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RATVISION_WERROR "Treat compiler warnings as errors" OFF)
option(RATVISION_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(RATVISION_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RATVISION_BUILD_BENCH "Build the Google Benchmark executables" ON)

# lld links the many test executables (and the sanitizer build's large
# ones) several times faster than the default linker.
option(RATVISION_LLD "Link with lld when the compiler accepts -fuse-ld=lld" ON)
if(RATVISION_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld RATVISION_HAVE_LLD)
  if(RATVISION_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RatVisionHelpers)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio features2d calib3d flann)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Where the real datasets live when present (tests skip without them).
set(RATVISION_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder holding the real datasets (nordland-64x32, corridor-160x120)")

add_subdirectory(common)
add_subdirectory(datasets)
add_subdirectory(descriptors)
add_subdirectory(matching)
add_subdirectory(odometry)
add_subdirectory(slam)
add_subdirectory(eval)
add_subdirectory(apps)

if(RATVISION_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(RATVISION_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
