#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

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

/// A user's value or key as echoed in a one-line message: control characters
/// (a newline in a JSON string) become '?', and beyond `max` bytes it is cut at
/// a UTF-8 character boundary, followed by "... (N bytes)".
inline std::string abbreviate(std::string_view s, size_t max = 80) {
  size_t n = s.size();
  if (n > max) {
    n = max;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  }
  std::string out;
  out.reserve(n + 24);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out += c < 0x20 || c == 0x7F ? '?' : s[i];
  }
  if (n < s.size()) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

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
