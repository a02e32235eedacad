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
#include <map>
#include <string>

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
  for (int i = 1; i <= 3; ++i) {
    const fs::path dir = fresh("tune_shard" + std::to_string(i));
    ASSERT_EQ(tune(dir, "--shard " + std::to_string(i) + "/3").status, 0);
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

}  // namespace
