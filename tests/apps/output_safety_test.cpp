// The output folder promises (docs/reliability.md): the tool deletes only
// what it made, replacement is atomic even under SIGKILL, concurrent runs to
// one folder cannot both succeed, and output problems fail before any work.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace ratvision::testing;

// Every file under `dir` (relative path -> bytes).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = slurp(e.path());
  }
  return files;
}

std::set<std::string> names(const std::map<std::string, std::string>& files) {
  std::set<std::string> out;
  for (const auto& [name, unused] : files) out.insert(name);
  return out;
}

// Temporary folders of ours in `parent`.
std::vector<fs::path> tempFolders(const fs::path& parent) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(parent)) {
    if (e.path().filename().string().rfind(".ratvision-tmp-", 0) == 0) out.push_back(e.path());
  }
  return out;
}

// A tiny synthetic world (about 90 frames) and one descriptor: a run takes
// well under a second. `world_json` gives another world.
std::string tinyBench(const fs::path& out, const std::string& world_json = R"({"width": 160, "height": 120, "speed": 0.6})") {
  const fs::path world = tmpRoot() / ("world_" + std::to_string(std::hash<std::string>{}(world_json)) + ".json");
  const fs::path ip = tmpRoot() / "ip.json";
  std::ofstream(world, std::ios::trunc) << world_json;
  std::ofstream(ip, std::ios::trunc) << R"({"descriptor": "intensity_profile"})";
  return "bench --quiet --synth-config " + world.string() + " --config " + ip.string() + " --out " + out.string();
}

void writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::trunc) << text;
}

TEST(OutputSafety, TrailingSlashAndDotsAreTheSameFolder) {
  const fs::path dir = fresh("slash");
  fs::create_directories(dir);
  // An existing empty folder given as DIR/ is filled, not removed.
  Result r = run(tinyBench(dir.string() + "/"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "results.json"));
  EXPECT_TRUE(tempFolders(tmpRoot()).empty());
  // A user's folder given as DIR/ with --force is refused and kept whole.
  const fs::path user = fresh("slash_user");
  writeFile(user / "notes.txt", "mine");
  r = run(tinyBench(user.string() + "/") + " --force");
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find(user.string() + ": is not a RatVision run folder"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(user), (std::map<std::string, std::string>{{"notes.txt", "mine"}}));
  // a/./b and a//b name b.
  const fs::path b = fresh("dots_b");
  r = run(tinyBench((tmpRoot() / "." / "dots_b").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(b / "results.json"));
  r = run(tinyBench(tmpRoot().string() + "//dots_b"));
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find(b.string() + ": output folder exists and is not empty"), std::string::npos) << r.err;
}

TEST(OutputSafety, RefusesTheCurrentFolderItsAncestorsHomeAndRoot) {
  // The current folder and its parents look like run folders here, so only
  // the rule that refuses them outright keeps them.
  const fs::path top = fresh("cwd_top"), cwd = top / "inner";
  writeFile(top / ".ratvision-run", R"({"id": "fake"})");
  writeFile(cwd / ".ratvision-run", R"({"id": "fake2"})");
  writeFile(cwd / "data.txt", "precious");
  const auto before = snapshot(top);
  for (const std::string& out : std::vector<std::string>{".", "./", "..", "../inner", top.string(), cwd.string() + "/."}) {
    Result r = run(tinyBench(out) + " --force", "cd " + cwd.string() + " &&");
    EXPECT_EQ(r.status, 5) << out;
    EXPECT_NE(r.err.find("refusing to write into the current folder or one that contains it"), std::string::npos)
        << out << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u);
  }
  EXPECT_EQ(snapshot(top), before);
  // The home folder (a stand-in: HOME points at a fake run folder).
  const fs::path home = fresh("home");
  writeFile(home / ".ratvision-run", R"({"id": "fake3"})");
  writeFile(home / "thesis.tex", "years of work");
  for (const std::string& out : std::vector<std::string>{home.string(), "~"}) {
    Result r = run(tinyBench(out) + " --force", "cd " + tmpRoot().string() + " && export HOME=" + home.string() + " &&");
    EXPECT_EQ(r.status, 5) << out;
    EXPECT_NE(r.err.find("refusing to write into the home folder"), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(home / "thesis.tex"), "years of work");
  Result r = run(tinyBench("/"));
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find("refusing to write into the root folder"), std::string::npos) << r.err;
}

TEST(OutputSafety, ASymbolicLinkOrAFileIsRefused) {
  const fs::path real = fresh("link_target"), link = fresh("link");
  writeFile(real / ".ratvision-run", R"({"id": "x"})");
  writeFile(real / "results.json", "{}");
  fs::create_directory_symlink(real, link);
  Result r = run(tinyBench(link.string()) + " --force");
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find(link.string() + ": is a symbolic link"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(real / "results.json"), "{}");
  const fs::path file = fresh("a_file");
  writeFile(file, "text");
  r = run(tinyBench(file.string()) + " --force");
  EXPECT_EQ(r.status, 5);
  EXPECT_NE(r.err.find(file.string() + ": exists and is not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(file), "text");
}

// Kills the run after its N-th file operation, for every N, while it
// replaces a complete run folder: at every N the folder is the old one
// byte for byte, or a complete new one.
void killAtEveryOperation(const std::string& args, const fs::path& out, const fs::path& reference) {
  ASSERT_EQ(run(args).status, 0);
  ASSERT_EQ(run(args.substr(0, args.find(" --out ")) + " --out " + reference.string()).status, 0);
  const std::set<std::string> complete = names(snapshot(reference));
  auto before = snapshot(out);
  int n = 1;
  for (;; ++n) {
    ASSERT_LT(n, 500) << "the run never finished";
    Result r = run(args + " --force", "RATVISION_TEST_KILL_AFTER_OPS=" + std::to_string(n));
    if (r.status == 0) break;
    ASSERT_EQ(r.signal, SIGKILL) << "N = " << n << ": " << r.err;
    const auto now = snapshot(out);
    if (now.at(".ratvision-run") == before.at(".ratvision-run")) {
      EXPECT_EQ(now, before) << "N = " << n << ": the old folder changed";
    } else {
      EXPECT_EQ(names(now), complete) << "N = " << n << ": the new folder is incomplete";
      before = now;
    }
  }
  EXPECT_GT(n, 5);
  // The finished run removed the temporary folders the killed ones left.
  EXPECT_TRUE(tempFolders(out.parent_path()).empty());
}

TEST(OutputSafety, SigkillAtAnyPointOfABenchLeavesOldOrNewComplete) {
  const fs::path parent = fresh("kill_bench");
  killAtEveryOperation(tinyBench(parent / "run"), parent / "run", fresh("kill_bench_ref"));
}

TEST(OutputSafety, SigkillAtAnyPointOfDescribeLeavesOldOrNewComplete) {
  const fs::path parent = fresh("kill_describe"), image = tmpRoot() / "describe.pgm";
  std::ofstream(image, std::ios::binary) << "P5 64 32 255\n" << std::string(64 * 32, '\x80');
  const std::string args = "describe " + image.string() + " --descriptor intensity_profile --out " +
                           (parent / "d").string();
  killAtEveryOperation(args, parent / "d", fresh("kill_describe_ref"));
}

// Runs two commands at once; returns their exit statuses.
std::pair<int, int> concurrently(const std::string& a, const std::string& b, const std::string& prefix = "") {
  const fs::path s1 = tmpRoot() / "status1", s2 = tmpRoot() / "status2";
  const std::string exe = RATVISION_EXE;
  const std::string cmd = prefix + " { (" + exe + " " + a + " >/dev/null 2>&1; echo $? >" + s1.string() + ") & (" +
                          exe + " " + b + " >/dev/null 2>&1; echo $? >" + s2.string() + ") & wait; }";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return {std::stoi(slurp(s1)), std::stoi(slurp(s2))};
}

TEST(OutputSafety, OfTwoConcurrentRunsToOneFolderExactlyOneSucceeds) {
  // Runs of about 2 s (2,664 frames): both pass their start checks long
  // before either commits, so they really race.
  const fs::path parent = fresh("race"), out = parent / "run";
  const std::string args = tinyBench(out, R"({"width": 160, "height": 120, "laps": 6})");
  auto [a, b] = concurrently(args, args);
  EXPECT_EQ(std::min(a, b), 0);
  EXPECT_EQ(std::max(a, b), 5);
  EXPECT_TRUE(Json::parse(slurp(out / "results.json"))["runs"].is_array());
  EXPECT_TRUE(tempFolders(parent).empty());
  // Both replacing the same run folder with --force: one wins, and the
  // other does not replace the winner's folder.
  std::tie(a, b) = concurrently(args + " --force", args + " --force");
  EXPECT_EQ(std::min(a, b), 0);
  EXPECT_EQ(std::max(a, b), 5);
  EXPECT_TRUE(Json::parse(slurp(out / "results.json"))["runs"].is_array());
  EXPECT_TRUE(tempFolders(parent).empty());
}

TEST(OutputSafety, DefaultRunFolderNamesNeverCollide) {
  const fs::path cwd = fresh("default_names");
  fs::create_directories(cwd);
  std::string args = tinyBench("X");
  args = args.substr(0, args.find(" --out "));
  auto [a, b] = concurrently(args, args, "cd " + cwd.string() + " &&");
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 0);
  size_t folders = 0;
  for (const auto& e : fs::directory_iterator(cwd / "runs")) {
    EXPECT_TRUE(fs::exists(e.path() / "results.json")) << e.path();
    ++folders;
  }
  EXPECT_EQ(folders, 2u);
}

TEST(OutputSafety, StaleTemporaryFoldersOfDeadRunsAreRemoved) {
  const fs::path parent = fresh("stale");
  const fs::path dead = parent / ".ratvision-tmp-2147483000-dead";  // no such process
  const fs::path live = parent / (".ratvision-tmp-" + std::to_string(::getpid()) + "-live");
  const fs::path foreign = parent / ".ratvision-tmp-2147483001-user";  // no marker: not ours
  writeFile(dead / ".ratvision-run", R"({"id": "d"})");
  writeFile(dead / "results.json", "{}");
  writeFile(live / ".ratvision-run", R"({"id": "l"})");
  writeFile(foreign / "notes.txt", "mine");
  ASSERT_EQ(run(tinyBench(parent / "run")).status, 0);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live / ".ratvision-run"));
  EXPECT_EQ(slurp(foreign / "notes.txt"), "mine");
}

TEST(OutputSafety, OutputProblemsFailBeforeAnyWork) {
  const fs::path file = fresh("parent_file");
  writeFile(file, "x");
  struct Case {
    std::string out, message;
  };
  const std::string long_name(300, 'n');
  for (const Case& c : {Case{"/proc/ratvision_test/run", "/proc/ratvision_test: cannot create folder"},
                        Case{(file / "run").string(), file.string() + ": is not a folder"},
                        Case{(tmpRoot() / long_name).string(), "the name is longer than"}}) {
    const auto t0 = std::chrono::steady_clock::now();
    Result r = run("bench --quiet --out " + c.out);  // the full default run would take seconds
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 5) << c.out;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_LT(s, 2.0) << c.out;
  }
  EXPECT_EQ(slurp(file), "x");
}

TEST(OutputSafety, AFailedRunLeavesNothingBehind) {
  const fs::path parent = fresh("nothing_left");
  fs::create_directories(parent);
  const fs::path gt = parent / "gt.csv";
  writeFile(gt, "query,ref\n");
  const fs::path frames = parent / "frames";
  fs::create_directories(frames);
  const fs::path out = parent / "made" / "deeper" / "run";
  Result r = run("bench --quiet --images " + frames.string() + " --gt " + gt.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_FALSE(fs::exists(parent / "made"));  // the parents it made are gone again
  EXPECT_TRUE(tempFolders(parent).empty());
  // A failed default run removes its reserved runs/<date-time> folder.
  r = run("bench --quiet --gt-radius 1e-9", "cd " + parent.string() + " &&");
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_FALSE(fs::exists(parent / "runs"));
}

}  // namespace
