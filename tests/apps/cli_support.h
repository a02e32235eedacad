#pragma once

// Running the `ratvision` binary from tests: exit status, stdout, stderr.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace ratvision::testing {

struct Result {
  int status = -1;  // exit status; -1 when killed by a signal
  int signal = 0;   // the signal that ended it, if any
  std::string err;  // stderr
  std::string out;  // stdout
};

/// Runs `ratvision ARGS` through the shell; `prefix` goes before it (e.g.
/// "cd DIR && VAR=1").
inline Result run(const std::string& args, const std::string& prefix = "") {
  const fs::path out = tmpRoot() / "stdout.txt", err = tmpRoot() / "stderr.txt";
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

/// The temporary files and folders (`.ratvision-tmp-*`) in `dir`, one name
/// per line; "" when there are none.
inline std::string leftovers(const fs::path& dir) {
  std::string names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(".ratvision-tmp-", 0) == 0) names += e.path().filename().string() + "\n";
  return names;
}

/// A folder that is not a run folder (it holds one file); its path.
inline fs::path plainFolder() {
  const fs::path d = tmpRoot() / "plain_folder";
  fs::create_directories(d);
  std::ofstream(d / "notes.txt") << "mine\n";
  return d;
}

/// A file tmpRoot()/name holding `text` (written when absent); its path.
inline fs::path config(const std::string& name, const std::string& text) {
  const fs::path p = tmpRoot() / name;
  if (!fs::exists(p)) std::ofstream(p) << text;
  return p;
}

/// One small run folder (made once per test program): `command` on a
/// synthetic world of the given size with the intensity profile.
inline const fs::path& smallRun(const std::string& command, const std::string& size = "160, \"height\": 120") {
  static std::map<std::string, fs::path> made;
  const std::string key = command + size;
  if (!made.count(key)) {
    const fs::path world = config("world" + std::to_string(made.size()) + ".json", "{\"width\": " + size + "}");
    const fs::path intensity =
        config("intensity.json", R"({"descriptor": "intensity_profile", "options": {}, "source": "test"})");
    const fs::path out = fresh("run_" + std::to_string(made.size()));
    const Result r = run(command + " --quiet --synth-config " + world.string() + " --config " + intensity.string() +
                         (command == "slam" ? " --backend cuf" : "") + " --out " + out.string());
    EXPECT_EQ(r.status, 0) << r.err;
    made[key] = out;
  }
  return made[key];
}

/// Two broken copies of a run folder: `cut`, whose results.json is cut in
/// half, and `unfinished`, which has none.
struct BrokenRuns {
  fs::path cut;         // results.json cut short
  fs::path unfinished;  // no results.json
};
inline BrokenRuns brokenCopies(const fs::path& run, const std::string& prefix) {
  const BrokenRuns b{fresh(prefix + "cut_run"), fresh(prefix + "unfinished_run")};
  fs::copy(run, b.cut, fs::copy_options::recursive);
  fs::copy(run, b.unfinished, fs::copy_options::recursive);
  const std::string text = slurp(run / "results.json");
  std::ofstream(b.cut / "results.json", std::ios::trunc) << text.substr(0, text.size() / 2);
  fs::remove(b.unfinished / "results.json");
  return b;
}

inline size_t lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

/// The data lines of a CSV file, split at commas (the header dropped).
inline std::vector<std::vector<std::string>> csvRows(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::istringstream l(line);
    for (std::string f; std::getline(l, f, ',');) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

}  // namespace ratvision::testing
