#pragma once

// The datasets tests' check of a refused input file.

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "common/error.h"

namespace ratvision::testing {

/// The message of the input error f throws; "no error" when it throws none.
/// Fails the test when the error is of another kind or not one line.
inline std::string inputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  }
  return "no error";
}

}  // namespace ratvision::testing
