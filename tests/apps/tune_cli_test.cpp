// End-to-end tests of `ratvision tune`: the ranking and its best trial
// against `bench`, resuming a log cut short, shards, bad input.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace ratvision::testing;

const std::string& world() {
  static const std::string args = "--synth-config " + writeFile("tune_world.json", R"({"width": 160, "height": 120})").string();
  return args;
}

const fs::path& spaceFile() {
  static const fs::path p = writeFile("space.json", R"({"vt_match_threshold": {"min": 0.05, "max": 0.1, "step": 0.025},
                                                         "vt_shift_match": [2, 5]})");
  return p;
}

Result tune(const fs::path& out, const std::string& extra = "") {
  return run("tune --quiet " + world() + " --space " + spaceFile().string() + " --out " + out.string() + " " + extra);
}

// trial index -> metrics, from a log.
std::map<size_t, Json> trialMetrics(const fs::path& dir) {
  std::map<size_t, Json> out;
  std::ifstream in(dir / "trials.jsonl");
  std::string line;
  std::getline(in, line);  // the sweep
  while (std::getline(in, line)) {
    const Json j = Json::parse(line);
    out[j["trial"].get<size_t>()] = j["metrics"];
  }
  return out;
}

// Three shards of the default space, made once.
const std::vector<fs::path>& threeShards() {
  static const std::vector<fs::path> dirs = [] {
    std::vector<fs::path> d;
    for (int i = 1; i <= 3; ++i) {
      d.push_back(fresh("tune_shard" + std::to_string(i)));
      EXPECT_EQ(tune(d.back(), "--shard " + std::to_string(i) + "/3").status, 0);
    }
    return d;
  }();
  return dirs;
}

TEST(TuneCli, RanksEveryTrialAndItsBestIsWhatBenchGets) {
  const fs::path dir = fresh("tune_rank");
  const Result r = tune(dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto metrics = trialMetrics(dir);
  ASSERT_EQ(metrics.size(), 6u);  // 3 thresholds x 2 shifts
  const auto rows = csvRows(dir / "ranking.csv");
  ASSERT_EQ(rows.size(), 6u);
  for (size_t i = 1; i < rows.size(); ++i) {
    const double prev = metrics.at(std::stoul(rows[i - 1][1]))["auc"], cur = metrics.at(std::stoul(rows[i][1]))["auc"];
    EXPECT_GE(prev, cur) << i;  // best first
  }
  // best.json is the top trial as a config file: bench gets its numbers exactly.
  const fs::path bench = fresh("tune_bench");
  ASSERT_EQ(run("bench --quiet " + world() + " --config " + (dir / "best.json").string() + " --out " + bench.string()).status, 0);
  const Json b = Json::parse(slurp(bench / "results.json"))["runs"][0];
  const Json& top = metrics.at(std::stoul(rows[0][1]));
  EXPECT_EQ(b["retrieval"]["auc"], top["auc"]);
  EXPECT_EQ(b["retrieval"]["r_at_100p"], top["r_at_100p"]);
  EXPECT_EQ(b["learning"]["precision"], top["precision"]);
  EXPECT_EQ(b["learning"]["tp"], top["tp"]);
  EXPECT_EQ(b["learning"]["fp"], top["fp"]);
  // tune.png: two dimensions, one heat map.
  const cv::Mat png = cv::imread((dir / "tune.png").string());
  EXPECT_EQ(png.cols, 800);
  EXPECT_EQ(png.rows, 600);
}

// Lines of a file (a cut-short last one counted).
size_t fileLines(const fs::path& path) {
  const std::string text = slurp(path);
  return lines(text) + (!text.empty() && text.back() != '\n');
}

TEST(TuneCli, KilledMidRunItResumesToTheSameRanking) {
  // 51 trials, each its own descriptor, one at a time: long enough to be killed in.
  const fs::path space = writeFile("kill_space.json", R"({"template_x_size": {"min": 20, "max": 120, "step": 2}})");
  const std::string args = "tune --quiet " + world() + " --jobs 1 --space " + space.string() + " --out ";
  const fs::path whole = fresh("tune_unkilled"), killed = fresh("tune_killed");
  ASSERT_EQ(run(args + whole.string()).status, 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(RATVISION_EXE) + " " + args + killed.string() + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once three trials are in the log (sweep line + 3), whatever it is doing then.
  int status = 0;
  bool ended = false;
  for (int i = 0; i < 60000 && !ended; ++i) {
    if (fs::exists(killed / "trials.jsonl") && fileLines(killed / "trials.jsonl") >= 4) break;
    ended = waitpid(pid, &status, WNOHANG) == pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(ended) << "tune ended before it was killed";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  const size_t kept = fileLines(killed / "trials.jsonl") - 1;
  ASSERT_LT(kept, 51u) << "the sweep finished before the kill";
  // Every complete line of the log reads; the resumed run finishes the rest.
  const Result r = run(args + killed.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(trialMetrics(killed), trialMetrics(whole));
  EXPECT_EQ(slurp(killed / "ranking.csv"), slurp(whole / "ranking.csv"));
  EXPECT_EQ(slurp(killed / "ranking.md"), slurp(whole / "ranking.md"));
}

TEST(TuneCli, ALogCutShortIsResumedToTheSameRanking) {
  const fs::path whole = fresh("tune_whole"), cut = fresh("tune_cut");
  ASSERT_EQ(tune(whole).status, 0);
  ASSERT_EQ(tune(cut).status, 0);
  // Keep the sweep and two trials, then half a line: as a kill mid-write leaves it.
  std::ifstream in(cut / "trials.jsonl");
  std::string sweep, t1, t2, t3;
  std::getline(in, sweep), std::getline(in, t1), std::getline(in, t2), std::getline(in, t3);
  in.close();
  std::ofstream(cut / "trials.jsonl", std::ios::trunc) << sweep << "\n" << t1 << "\n" << t2 << "\n" << t3.substr(0, t3.size() / 2);
  const Result r = run("tune " + world() + " --space " + spaceFile().string() + " --out " + cut.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("dropped a last line cut short"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("6 trials in this shard, 2 finished before, 4 to run"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(cut / "ranking.csv"), slurp(whole / "ranking.csv"));
  EXPECT_EQ(slurp(cut / "best.json").substr(0, 80), slurp(whole / "best.json").substr(0, 80));
  EXPECT_EQ(trialMetrics(cut), trialMetrics(whole));
}

TEST(TuneCli, ThreeShardsTogetherAreTheWholeSweep) {
  const fs::path whole = fresh("tune_all");
  ASSERT_EQ(tune(whole).status, 0);
  std::map<size_t, Json> merged;
  for (const fs::path& dir : threeShards()) {
    const auto part = trialMetrics(dir);
    EXPECT_EQ(part.size(), 2u);
    for (const auto& [k, v] : part) EXPECT_TRUE(merged.emplace(k, v).second) << "trial " << k << " in two shards";
  }
  EXPECT_EQ(merged, trialMetrics(whole));
  // `tune merge` makes one folder of them with the ranking of the whole run.
  const fs::path out = fresh("tune_merged");
  const Result m = run("tune merge --quiet " + (tmpRoot() / "tune_shard1").string() + " " +
                       (tmpRoot() / "tune_shard2").string() + " " + (tmpRoot() / "tune_shard3").string() + " --out " +
                       out.string());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(trialMetrics(out), trialMetrics(whole));
  EXPECT_EQ(slurp(out / "ranking.csv"), slurp(whole / "ranking.csv"));
}

TEST(TuneCli, TheTopTrialsAreScoredOnHeldOutDataAsBenchScoresThem) {
  // Tuned on frames 0-599 of the world, held out: frames 300 to the end (another range is all it takes).
  const fs::path dir = fresh("tune_held");
  const Result r = tune(dir, "--frames 0:600 --eval-on-frames 300: --eval-top 2");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = csvRows(dir / "ranking.csv");
  ASSERT_EQ(rows.size(), 6u);
  const std::string header = slurp(dir / "ranking.csv").substr(0, slurp(dir / "ranking.csv").find('\n'));
  EXPECT_NE(header.find(",auc,held_out_auc,r_at_100p,"), std::string::npos) << header;
  // Columns: rank, trial, 2 options, auc, held_out_auc.
  EXPECT_FALSE(rows[0][5].empty());
  EXPECT_FALSE(rows[1][5].empty());
  EXPECT_TRUE(rows[2][5].empty());  // only the top 2 are held out
  const Json held = Json::parse(slurp(dir / "held_out.json"));
  ASSERT_EQ(held["trials"].size(), 2u);
  EXPECT_EQ(held["dataset"]["frames"], Json({300, 888}));
  EXPECT_EQ(held["trials"][0]["trial"].get<size_t>(), std::stoul(rows[0][1]));
  // The best trial on the held-out frames, by bench: the same numbers.
  const fs::path bench = fresh("tune_held_bench");
  ASSERT_EQ(run("bench --quiet " + world() + " --frames 300: --config " + (dir / "best.json").string() + " --out " + bench.string()).status, 0);
  const Json b = Json::parse(slurp(bench / "results.json"));
  EXPECT_EQ(b["dataset"]["frames"], Json({300, 888}));
  EXPECT_EQ(b["runs"][0]["retrieval"]["auc"], held["trials"][0]["metrics"]["auc"]);
  EXPECT_EQ(b["runs"][0]["learning"]["tp"], held["trials"][0]["metrics"]["tp"]);
  // A second dataset of its own: another synthetic world.
  const fs::path other = writeFile("held_world.json", R"({"width": 160, "height": 120, "seed": 7})");
  const fs::path dir2 = fresh("tune_held_world");
  const Result r2 = tune(dir2, "--eval-on-synth-config " + other.string() + " --eval-top 1");
  ASSERT_EQ(r2.status, 0) << r2.err;
  const Json held2 = Json::parse(slurp(dir2 / "held_out.json"));
  EXPECT_EQ(held2["dataset"]["synthetic"]["seed"], 7);
  EXPECT_EQ(held2["trials"].size(), 1u);
  // Run again without held-out data: the stale file goes, the column too.
  ASSERT_EQ(tune(dir2).status, 0);
  EXPECT_FALSE(fs::exists(dir2 / "held_out.json"));
  EXPECT_EQ(slurp(dir2 / "ranking.csv").find("held_out"), std::string::npos);
}

TEST(TuneCli, BadInputIsOneLineNamingItAndLeavesNothing) {
  const fs::path unknown = writeFile("bad_space.json", R"({"vt_treshold": [0.1]})");
  const fs::path other = writeFile("other_space.json", R"({"vt_match_threshold": [0.05]})");
  struct Case {
    std::string args;
    int status;
    std::string names;
  };
  const Case cases[] = {
      {"--space " + unknown.string(), 3, unknown.string() + ": unknown option 'vt_treshold'; valid options:"},
      {"--space " + spaceFile().string() + " --shard 3/2", 3, "--shard '3/2'"},
      {"--space " + spaceFile().string() + " --shard 0/0", 3, "--shard '0/0'"},
      {"--space " + spaceFile().string() + " --metric auroc", 3, "--metric 'auroc': valid metrics: auc"},
      {"--space " + spaceFile().string() + " --metric f1 --mode retrieval", 3, "--metric f1 is a learning metric"},
      {"--space " + spaceFile().string() + " --strategy random", 3, "--strategy random needs --trials N"},
      {"--space " + spaceFile().string() + " --frames 5:2", 3, "--frames '5:2': an empty range"},
      {"--space " + spaceFile().string() + " --frames 1-9", 3, "--frames '1-9': expected A:B"},
      {"--space " + spaceFile().string() + " --frames 0:889", 3, "--frames '0:889': the data has 888 frames"},
      {"--space " + spaceFile().string() + " --eval-on-frames x:", 3, "--eval-on-frames 'x:': expected A:B"},
      {"--space " + spaceFile().string() + " --eval-on-frames 0:", 3, "the held-out data is the tuning data"},
      {"--space " + spaceFile().string() + " --eval-on-gt gt.csv", 3, "--eval-on-gt needs held-out data"},
      {"--space " + spaceFile().string() + " --eval-on-ref a", 3, "--eval-on-ref and --eval-on-query go together"},
  };
  for (const Case& c : cases) {
    const fs::path out = fresh("tune_bad");
    const Result r = run("tune --quiet " + world() + " " + c.args + " --out " + out.string());
    EXPECT_EQ(r.status, c.status) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A folder of another sweep is refused and left as it was.
  const fs::path dir = fresh("tune_other");
  ASSERT_EQ(tune(dir).status, 0);
  const std::string log = slurp(dir / "trials.jsonl");
  const Result r = run("tune --quiet " + world() + " --space " + other.string() + " --out " + dir.string());
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find((dir / "trials.jsonl").string() + ": the trials of another sweep"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "trials.jsonl"), log);
  // So is one of the same space on other data (here: other frames of the world).
  const Result d = tune(dir, "--frames 0:600");
  EXPECT_EQ(d.status, 4) << d.err;
  EXPECT_EQ(lines(d.err), 1u) << d.err;
  EXPECT_NE(d.err.find((dir / "trials.jsonl").string() + ": the trials of another sweep"), std::string::npos) << d.err;
  EXPECT_EQ(slurp(dir / "trials.jsonl"), log);
  // Merging folders of two sweeps is refused, nothing made.
  const fs::path second = fresh("tune_other2"), merged = fresh("tune_merge_bad");
  ASSERT_EQ(run("tune --quiet " + world() + " --space " + other.string() + " --out " + second.string()).status, 0);
  const Result mr = run("tune merge --quiet " + dir.string() + " " + second.string() + " --out " + merged.string());
  EXPECT_EQ(mr.status, 4) << mr.err;
  EXPECT_EQ(lines(mr.err), 1u) << mr.err;
  EXPECT_NE(mr.err.find(second.string() + ": a shard of another sweep"), std::string::npos) << mr.err;
  EXPECT_FALSE(fs::exists(merged));
  // A folder that is not ours is not written into.
  const fs::path mine = fresh("tune_users");
  fs::create_directories(mine);
  writeFile("tune_users/notes.txt", "mine");
  const Result u = tune(mine);
  EXPECT_EQ(u.status, 5) << u.err;
  EXPECT_NE(u.err.find("not a tune folder"), std::string::npos) << u.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(mine), fs::directory_iterator()), 1);
}

// The lines of a file, without their newlines.
std::vector<std::string> fileLinesOf(const fs::path& path) {
  std::vector<std::string> out;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// A finished tune folder of the default space (made once).
const fs::path& finishedTune() {
  static const fs::path dir = [] {
    const fs::path d = fresh("tune_finished");
    EXPECT_EQ(tune(d).status, 0);
    return d;
  }();
  return dir;
}

// ratvision ARGS started in the background (its output to files); its pid.
pid_t spawn(const std::string& args, const fs::path& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(RATVISION_EXE) + " " + args + " >/dev/null 2>" + err.string();
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int exitStatus(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -2;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(TuneCli, ADamagedLogIsOneInputErrorForResumeMergeTableAndReport) {
  const std::vector<std::string> good = fileLinesOf(finishedTune() / "trials.jsonl");
  ASSERT_EQ(good.size(), 7u);
  const auto with = [&](size_t line, const std::function<void(Json&)>& edit) {
    std::vector<std::string> l = good;
    Json j = Json::parse(l[line]);
    edit(j);
    l[line] = j.dump();
    std::string text;
    for (const auto& x : l) text += x + "\n";
    return text;
  };
  struct Case {
    std::string name, log, names;  // names: what the error says after the log's path
  };
  const Case cases[] = {
      {"deep", good[0] + "\n" + std::string(200'000, '[') + "\n", ":2: JSON nested deeper than 64 levels"},
      {"metrics_array", with(1, [](Json& t) { t["metrics"] = {1, 2}; }), ":2: 'metrics' must be an object"},
      {"params_string", with(2, [](Json& t) { t["params"] = "vt_shift_match=2"; }), ":3: 'params' must be an object"},
      {"string_metric", with(1, [](Json& t) { t["metrics"]["auc"] = "0.9"; }), ":2: metrics 'auc' must be a number or null"},
      {"params_other", with(1, [](Json& t) { t["params"]["vt_shift_match"] = t["params"]["vt_shift_match"] == 2 ? 5 : 2; }),
       ":2: params are not grid point"},
      {"params_keys", with(1, [](Json& t) { t["params"].erase("vt_shift_match"); }), ":2: params lack 'vt_shift_match'"},
      {"outside", with(1, [](Json& t) { t["trial"] = 6; }), ":2: trial 6 is outside the sweep's grid of 6 points"},
      {"numeric_mode", with(0, [](Json& s) { s["sweep"]["mode"] = 1; }), ":1: sweep field 'mode' must be"},
      {"empty", "", ": empty"},
      {"folder", "", ": is a directory"},
  };
  for (const Case& c : cases) {
    const fs::path dir = fresh("tune_damaged_" + c.name);
    fs::copy(finishedTune(), dir, fs::copy_options::recursive);
    const fs::path log = dir / "trials.jsonl";
    if (c.name == "folder") {
      fs::remove(log);
      fs::create_directories(log / "sub");
    } else {
      writeFile(fs::relative(log, tmpRoot()).string(), c.log);
    }
    const std::string before = c.name == "folder" ? "" : slurp(log);
    const fs::path merged = fresh("tune_damaged_merged"), page = tmpRoot() / "damaged.html";
    const std::pair<std::string, Result> runs[] = {
        {"resume", tune(dir)},
        {"merge", run("tune merge --quiet " + dir.string() + " --out " + merged.string())},
        {"table", run("table " + dir.string())},
        {"report", run("report " + dir.string() + " --out " + page.string())},
    };
    for (const auto& [command, r] : runs) {
      EXPECT_EQ(r.status, 4) << c.name << " " << command << ": " << r.err;
      EXPECT_EQ(lines(r.err), 1u) << c.name << " " << command << ": " << r.err;
      EXPECT_NE(r.err.find("ratvision: error: " + log.string() + c.names), std::string::npos)
          << c.name << " " << command << ": " << r.err;
    }
    EXPECT_FALSE(fs::exists(merged)) << c.name;
    EXPECT_FALSE(fs::exists(page)) << c.name;
    if (c.name != "folder") {
      EXPECT_EQ(slurp(log), before) << c.name;  // resume left the log as it was
    }
  }
}

TEST(TuneCli, ASecondRunOnAFolderBeingWrittenExits5NamingTheFirst) {
  // 51 trials one at a time: the first run is still writing when the second starts.
  const fs::path space = writeFile("lock_space.json", R"({"template_x_size": {"min": 20, "max": 120, "step": 2}})");
  const std::string args = "tune --quiet " + world() + " --jobs 1 --space " + space.string() + " --out ";
  const fs::path dir = fresh("tune_locked");
  const pid_t first = spawn(args + dir.string(), tmpRoot() / "first.err");
  ASSERT_GT(first, 0);
  bool ended = false;
  int status = 0;
  for (int i = 0; i < 30000 && !ended; ++i) {
    if (fs::exists(dir / "trials.jsonl") && fileLinesOf(dir / "trials.jsonl").size() >= 2) break;
    ended = waitpid(first, &status, WNOHANG) == first;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(ended) << "the first run ended before the second started: " << slurp(tmpRoot() / "first.err");
  const Result second = run(args + dir.string());
  EXPECT_EQ(second.status, 5) << second.err;
  EXPECT_EQ(lines(second.err), 1u) << second.err;
  EXPECT_NE(second.err.find(dir.string() + ": another `ratvision tune` is writing this tune folder (pid " +
                            std::to_string(first) + ": "),
            std::string::npos)
      << second.err;
  // Nor is it merged while it is written: its ranking would be of a part.
  const fs::path merged = fresh("tune_locked_merged");
  const Result m = run("tune merge --quiet " + dir.string() + " --out " + merged.string());
  EXPECT_EQ(m.status, 4) << m.err;
  EXPECT_EQ(lines(m.err), 1u) << m.err;
  EXPECT_NE(m.err.find(dir.string() + ": a `ratvision tune` run is still writing it (pid " + std::to_string(first) + ": "),
            std::string::npos)
      << m.err;
  EXPECT_FALSE(fs::exists(merged));
  // The lock goes with its process: after a kill the next run resumes, every trial once.
  ASSERT_EQ(kill(first, SIGKILL), 0);
  ASSERT_EQ(waitpid(first, &status, 0), first);
  const Result third = run(args + dir.string());
  ASSERT_EQ(third.status, 0) << third.err;
  EXPECT_EQ(trialMetrics(dir).size(), 51u);
  EXPECT_EQ(fileLinesOf(dir / "trials.jsonl").size(), 52u);  // no trial twice
}

TEST(TuneCli, OfTwoRunsOnOneNewFolderExactlyOneProceeds) {
  for (int round = 0; round < 3; ++round) {
    const fs::path dir = fresh("tune_race" + std::to_string(round));
    const fs::path err_a = tmpRoot() / "race_a.err", err_b = tmpRoot() / "race_b.err";
    const std::string args = "tune --quiet " + world() + " --space " + spaceFile().string() + " --out " + dir.string();
    const pid_t a = spawn(args, err_a), b = spawn(args, err_b);
    const int sa = exitStatus(a), sb = exitStatus(b);
    EXPECT_TRUE((sa == 0 && sb == 5) || (sa == 5 && sb == 0)) << round << ": " << sa << " " << sb << "\n"
                                                              << slurp(err_a) << slurp(err_b);
    const std::string loser = sa == 0 ? slurp(err_b) : slurp(err_a);
    EXPECT_EQ(lines(loser), 1u) << loser;
    EXPECT_NE(loser.find(dir.string()), std::string::npos) << loser;
    EXPECT_EQ(fileLinesOf(dir / "trials.jsonl").size(), 7u) << round;  // the sweep and 6 trials, each once
    EXPECT_EQ(trialMetrics(dir).size(), 6u);
    for (const auto& e : fs::directory_iterator(tmpRoot()))
      EXPECT_EQ(e.path().filename().string().find(".ratvision-tmp-"), std::string::npos) << e.path();
  }
}

TEST(TuneCli, ASeedIsAnUnsigned64BitIntegerAsWritten) {
  for (const char* bad : {"-1", "18446744073709551616", "+5", "1e3", "0x10", " 7"}) {
    const fs::path out = fresh("tune_seed");
    const Result r = run("tune --quiet " + world() + " --space " + spaceFile().string() +
                         " --strategy random --trials 2 --seed '" + bad + "' --out " + out.string());
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::string("'") + bad + "' is not an integer in [0, 18446744073709551615]"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  const fs::path out = fresh("tune_seed_max");
  const Result r = run("tune --quiet " + world() + " --space " + spaceFile().string() +
                       " --strategy random --trials 1 --seed 18446744073709551615 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Json::parse(fileLinesOf(out / "trials.jsonl").at(0))["sweep"]["seed"].get<uint64_t>(), 18446744073709551615ull);
}

TEST(TuneCli, ASpaceIsBoundedBeforeItIsExpanded) {
  struct Case {
    std::string space, names;
  };
  const Case cases[] = {
      {R"({"vt_match_threshold": {"min": 0.001, "max": 1, "log": true, "count": 1e12}})",
       ": 'vt_match_threshold': 1000000000000 values, more than the limit of 1000000"},
      {R"({"vt_match_threshold": {"min": 0, "max": 1, "step": 1e-7}})", ": 'vt_match_threshold': 100000"},
      {R"({"vt_shift_match": {"min": 0, "max": 9999, "step": 1}, "vt_match_threshold": {"min": 0.001, "max": 1, "step": 0.001}})",
       ": search space: 1000 vt_match_threshold x 10000 vt_shift_match: 10000000 trials, more than the limit of 1000000"},
  };
  for (const Case& c : cases) {
    const fs::path space = writeFile("big_space.json", c.space), out = fresh("tune_big");
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = run("tune --quiet " + world() + " --space " + space.string() + " --out " + out.string());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(space.string() + c.names), std::string::npos) << r.err;
    EXPECT_LT(seconds, 2.0) << c.space;
    EXPECT_FALSE(fs::exists(out));
  }
}


TEST(TuneCli, MergeRefusesAMissingFolderOneGivenTwiceAndAMissingOrRepeatedShard) {
  const auto& s = threeShards();
  const fs::path copy = fresh("tune_shard1_copy"), link = tmpRoot() / "tune_shard1_link";
  fs::copy(s[0], copy, fs::copy_options::recursive);
  fs::remove(link);
  fs::create_directory_symlink(s[0], link);
  const std::string absent = (tmpRoot() / "no_such_tune").string();
  const std::pair<std::string, std::string> cases[] = {
      {s[0].string() + " " + absent, absent + ": no such folder"},
      {s[0].string() + " " + s[1].string() + " " + s[0].string() + "/", s[0].string() + "/: given twice (the same folder as " + s[0].string() + ")"},
      {s[0].string() + " " + link.string() + " " + s[2].string(), link.string() + ": given twice (the same folder as " + s[0].string() + ")"},
      {s[0].string() + " " + s[2].string(), "tune merge: shard 2/3 missing (2 of 3 given); merge every shard of the sweep"},
      {s[0].string() + " " + copy.string() + " " + s[1].string() + " " + s[2].string(), copy.string() + ": shard 1/3 again (" + s[0].string() + " holds it too)"},
      {s[0].string() + " " + finishedTune().string(), finishedTune().string() + ": shard 1/1, but " + s[0].string() + " is a shard of 3"},
  };
  for (const auto& [folders, names] : cases) {
    const fs::path out = fresh("tune_merge_refused");
    const Result r = run("tune merge --quiet " + folders + " --out " + out.string());
    EXPECT_EQ(r.status, 4) << folders << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("ratvision: error: " + names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // A shard's folder resumed as another shard would mix two slices.
  const Result r = tune(s[0], "--shard 2/3");
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_NE(r.err.find((s[0] / "trials.jsonl").string() + ": holds shard 1/3 of the sweep, not 2/3"), std::string::npos) << r.err;
  // All three: the whole sweep, recorded as 1/1.
  const fs::path out = fresh("tune_merge_all");
  ASSERT_EQ(run("tune merge --quiet " + s[0].string() + " " + s[1].string() + " " + s[2].string() + " --out " + out.string()).status, 0);
  EXPECT_EQ(Json::parse(fileLinesOf(out / "trials.jsonl").at(0))["shard"], "1/1");
}

TEST(TuneCli, AFailedWriteLeavesNoTemporaryFile) {
  // Files of at most 8 KB (ulimit -f in 512-byte blocks, SIGXFSZ ignored so
  // that write fails with EFBIG): the ranking files fit, tune.png does not.
  const fs::path dir = fresh("tune_full_disk");
  fs::copy(finishedTune(), dir, fs::copy_options::recursive);
  fs::remove(dir / "tune.png");
  const Result r = run("tune --quiet " + world() + " --space " + spaceFile().string() + " --out " + dir.string(),
                       "trap '' XFSZ; ulimit -f 16;");
  EXPECT_EQ(r.status, 5) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find((dir / "tune.png").string() + ": write failed"), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find("tmp"), std::string::npos) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "tune.png"));
  EXPECT_EQ(slurp(dir / "trials.jsonl"), slurp(finishedTune() / "trials.jsonl"));
}

}  // namespace
