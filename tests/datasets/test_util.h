#pragma once

// Helpers of the datasets tests: one temporary folder per test process,
// removed when the process exits, so that parallel runs (ctest -j, several
// build folders) never share files; and the message of an input error.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "common/error.h"

namespace ratvision::datasets::test_util {

class TempDir {
 public:
  TempDir()
      : path_(std::filesystem::temp_directory_path() /
              ("ratvision_datasets_test_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The process's temporary folder.
inline const std::filesystem::path& testDir() {
  static const TempDir dir;
  return dir.path();
}

/// A fresh empty folder testDir()/name.
inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path d = testDir() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Writes bytes (text or binary) to testDir()/name and returns its path.
inline std::filesystem::path writeFile(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p = testDir() / name;
  // A new file rather than a truncated one: ext4 flushes a file rewritten
  // after truncation to disk on close, which makes the fuzz loop 10x slower.
  std::filesystem::remove(p);
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(),
                                                             static_cast<std::streamsize>(bytes.size()));
  return p;
}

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

/// What f writes to the standard error stream (file descriptor 2, so also
/// what C libraries such as libpng, libjpeg or GStreamer print).
inline std::string stderrOf(const std::function<void()>& f) {
  const std::filesystem::path file = testDir() / "stderr.txt";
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
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Whether text contains part; for EXPECT_TRUE with the text in the failure.
inline ::testing::AssertionResult has(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

}  // namespace ratvision::datasets::test_util
