#pragma once

// Files of the tests: one temporary folder per test process, removed at the
// end of the test program, so that parallel runs (ctest -j, several build
// folders) never share files; and what a test reads back from them.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <system_error>
#include <utility>

namespace ratvision::testing {
namespace fs = std::filesystem;

/// Removes a folder when the test program ends (after the last test).
class RemoveAtEnd : public ::testing::Environment {
 public:
  explicit RemoveAtEnd(fs::path p) : p_(std::move(p)) {}
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(p_, ec);
  }

 private:
  fs::path p_;
};

/// The process's folder, <tmp>/ratvision_test_<pid>: created empty on first
/// use, removed at the end of the test program (also with gtest_main).
inline const fs::path& tmpRoot() {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("ratvision_test_" + std::to_string(::getpid()));
    fs::remove_all(p);  // left by an earlier process with the same id
    fs::create_directories(p);
    ::testing::AddGlobalTestEnvironment(new RemoveAtEnd(p));
    return p;
  }();
  return root;
}

/// Writes bytes (text or binary) to tmpRoot()/name, creating its folders;
/// returns its path.
inline fs::path writeFile(const std::string& name, const std::string& bytes) {
  const fs::path p = tmpRoot() / name;
  fs::create_directories(p.parent_path());
  // A new file rather than a truncated one: ext4 flushes a file rewritten
  // after truncation to disk on close, which makes the fuzz loop 10x slower.
  fs::remove(p);
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

/// A fresh empty folder tmpRoot()/name.
inline fs::path freshDir(const std::string& name) {
  const fs::path d = tmpRoot() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The whole file, byte for byte; "" when it cannot be read.
inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Whether text contains part; for EXPECT_TRUE with the text in the failure.
inline ::testing::AssertionResult has(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

/// What f writes to the standard error stream (file descriptor 2, so also
/// what C libraries such as libpng, libjpeg or GStreamer print).
inline std::string stderrOf(const std::function<void()>& f) {
  const fs::path file = tmpRoot() / "stderr.txt";
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ::dup2(fd, 2);
  ::close(fd);
  auto restore = [&] {
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
  };
  try {
    f();
  } catch (...) {
    restore();
    throw;
  }
  restore();
  return slurp(file);
}

}  // namespace ratvision::testing
