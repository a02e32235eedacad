# Compiler flags shared by every RatVision target.
function(ratvision_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(RATVISION_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(RATVISION_SANITIZE)
    # In a Debug build, -O1 as the ASan documentation advises (plain -O0 runs
    # the suite several times slower) and -g1, the line tables that reports
    # need, which compiles and links faster than full -g. Assertions stay on.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
        -fno-optimize-sibling-calls "$<$<CONFIG:Debug>:-O1;-g1>"
        # GCC warns that sanitizers raise the rate of false flow-analysis
        # warnings and advises against -Werror with them: these stay warnings
        # here (the Release build, -O3 and -Werror, still fails on them).
        -Wno-error=maybe-uninitialized -Wno-error=stringop-overflow -Wno-error=stringop-overread
        -Wno-error=array-bounds -Wno-error=nonnull -Wno-error=restrict -Wno-error=dangling-pointer
        -Wno-error=use-after-free -Wno-error=free-nonheap-object)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# ratvision_add_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates the library ratvision_<name> with the alias ratvision::<name>.
function(ratvision_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(ratvision_${name} STATIC ${ARG_SOURCES})
  add_library(ratvision::${name} ALIAS ratvision_${name})
  target_include_directories(ratvision_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(ratvision_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  ratvision_set_warnings(ratvision_${name})
endfunction()

# ratvision_add_test(<name> SOURCES ... DEPS ...): one GoogleTest executable
# registered with CTest test by test.
function(ratvision_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
      RATVISION_SHARED_DATA="${RATVISION_SHARED_DATA}"
      RATVISION_BINARY_DIR="${PROJECT_BINARY_DIR}")
  ratvision_set_warnings(${name})
  # GoogleTest, OpenCV's core and the usual standard headers, compiled once
  # for all test executables (tests/CMakeLists.txt).
  if(TARGET ratvision_test_pch)
    target_precompile_headers(${name} REUSE_FROM ratvision_test_pch)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
