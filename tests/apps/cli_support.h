#pragma once

// Running the `ratvision` binary from tests: exit status, stdout, stderr.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ratvision::testing {
namespace fs = std::filesystem;

/// Removes the test folder at the end of the test program.
class RemoveAtExit : public ::testing::Environment {
 public:
  explicit RemoveAtExit(fs::path p) : p_(std::move(p)) {}
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(p_, ec);
  }

 private:
  fs::path p_;
};

/// One folder per test process (CTest runs the cases in parallel), removed
/// at the end.
inline const fs::path& tmpRoot() {
  static const fs::path root = [] {
    fs::path p = fs::temp_directory_path() / ("ratvision_cli_test_" + std::to_string(::getpid()));
    fs::create_directories(p);
    ::testing::AddGlobalTestEnvironment(new RemoveAtExit(p));
    return p;
  }();
  return root;
}

struct Result {
  int status = -1;  // exit status; -1 when killed by a signal
  int signal = 0;   // the signal that ended it, if any
  std::string err;  // stderr
  std::string out;  // stdout
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `ratvision ARGS` through the shell; `prefix` goes before it (e.g.
/// "cd DIR && VAR=1"). Output files are per call id so calls can overlap.
inline Result run(const std::string& args, const std::string& prefix = "", const std::string& id = "") {
  const fs::path out = tmpRoot() / ("stdout" + id + ".txt"), err = tmpRoot() / ("stderr" + id + ".txt");
  const std::string cmd = (prefix.empty() ? "" : prefix + " ") + "exec " + std::string(RATVISION_EXE) + " " + args +
                          " >" + out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());  // sh execs the binary, so its own status comes back
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, WIFSIGNALED(raw) ? WTERMSIG(raw) : 0, slurp(err), slurp(out)};
}

/// A fresh (absent) path under the test folder.
inline fs::path fresh(const std::string& name) {
  fs::path d = tmpRoot() / name;
  fs::remove_all(d);
  return d;
}

inline size_t lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace ratvision::testing
