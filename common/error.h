#pragma once

#include <stdexcept>
#include <string>

namespace ratvision {

/// What went wrong, which the command line maps to its exit status.
enum class ErrorKind {
  kConfig = 3,  // an option or config file is wrong
  kInput = 4,   // an image, video or ground-truth file is wrong
  kOutput = 5,  // the output folder cannot be written
};

/// The one error type library code throws. The message names the file,
/// line, key or value at fault.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

[[noreturn]] inline void throwConfig(const std::string& message) {
  throw Error(ErrorKind::kConfig, message);
}
[[noreturn]] inline void throwInput(const std::string& message) {
  throw Error(ErrorKind::kInput, message);
}
[[noreturn]] inline void throwOutput(const std::string& message) {
  throw Error(ErrorKind::kOutput, message);
}

}  // namespace ratvision
