#pragma once

// The real datasets beside the project (../shared/data, RATVISION_SHARED_DATA).
// A test that needs them calls RATVISION_REQUIRE_SHARED_DATA(path): without
// the data it skips with a message, except when the environment variable CI
// is set (CI runs with CI=true), where it fails, so that a green CI means
// the real-data tests ran.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace ratvision::testing {

/// Whether the tests run under CI (the variable CI set and not "false" or "0").
inline bool runningUnderCi() {
  const char* ci = std::getenv("CI");
  if (ci == nullptr) return false;
  const std::string v(ci);
  return !v.empty() && v != "false" && v != "0";
}

/// RATVISION_SHARED_DATA / sub.
inline std::filesystem::path sharedData(const std::string& sub = "") {
  const std::filesystem::path root(RATVISION_SHARED_DATA);
  return sub.empty() ? root : root / sub;
}

}  // namespace ratvision::testing

/// Skips (or, under CI, fails) the current test when `folder` is not a folder.
#define RATVISION_REQUIRE_SHARED_DATA(folder)                                                     \
  do {                                                                                          \
    const std::filesystem::path ratvision_required_{folder};                                      \
    if (!std::filesystem::is_directory(ratvision_required_)) {                                  \
      if (::ratvision::testing::runningUnderCi())                                               \
        GTEST_FAIL() << "CI is set but the real data is missing: " << ratvision_required_;      \
      GTEST_SKIP() << "no real data at " << ratvision_required_;                                \
    }                                                                                           \
  } while (0)
