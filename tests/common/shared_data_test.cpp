// RATVISION_REQUIRE_SHARED_DATA: a missing real-data folder skips a test,
// except under CI, where it fails it.
#include "tests/support/shared_data.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace ratvision::testing {
namespace {

void requireMissingFolder() { RATVISION_REQUIRE_SHARED_DATA("/nonexistent/ratvision-shared-data"); }

class SharedData : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* ci = std::getenv("CI");
    if (ci) saved_ = ci;
    had_ = ci != nullptr;
  }
  void TearDown() override {
    if (had_) {
      ::setenv("CI", saved_.c_str(), 1);
    } else {
      ::unsetenv("CI");
    }
  }
  std::string saved_;
  bool had_ = false;
};

TEST_F(SharedData, MissingFolderFailsUnderCi) {
  ::setenv("CI", "true", 1);
  EXPECT_TRUE(runningUnderCi());
  EXPECT_FATAL_FAILURE(requireMissingFolder(), "CI is set but the real data is missing: \"/nonexistent");
}

TEST_F(SharedData, CiFalseOrUnsetIsNotCi) {
  ::unsetenv("CI");
  EXPECT_FALSE(runningUnderCi());
  for (const char* v : {"", "false", "0"}) {
    ::setenv("CI", v, 1);
    EXPECT_FALSE(runningUnderCi()) << "CI='" << v << "'";
  }
  ::setenv("CI", "1", 1);
  EXPECT_TRUE(runningUnderCi());
}

TEST_F(SharedData, ExistingFolderContinues) {
  ::setenv("CI", "true", 1);
  bool reached = false;
  [&] {
    RATVISION_REQUIRE_SHARED_DATA("/");
    reached = true;
  }();
  EXPECT_TRUE(reached);
}

}  // namespace
}  // namespace ratvision::testing
