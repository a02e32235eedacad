#include "eval/tune.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <numeric>

#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {
namespace fs = std::filesystem;

const Json& profileOptions() {
  static const Json kOptions = descriptors::Descriptor::create("intensity_profile", Json::object())->options();
  return kOptions;
}

std::vector<SearchDimension> space(const char* text) {
  return parseSearchSpace(Json::parse(text), profileOptions(), "space.json");
}

TEST(SearchSpace, ListsStepRangesAndLogRangesGiveTheirValuesInKeyOrder) {
  const auto dims = space(R"({"vt_shift_match": {"min": 0, "max": 6, "step": 2},
                               "vt_match_threshold": {"min": 0.05, "max": 0.1, "step": 0.025},
                               "vt_overlap": ["central", "full"]})");
  ASSERT_EQ(dims.size(), 3u);
  EXPECT_EQ(dims[0].key, "vt_match_threshold");  // keys sorted
  ASSERT_EQ(dims[0].values.size(), 3u);          // 0.1 is reached despite rounding
  EXPECT_DOUBLE_EQ(dims[0].values[1].get<double>(), 0.075);
  EXPECT_EQ(dims[1].key, "vt_overlap");
  EXPECT_EQ(dims[2].values, (std::vector<Json>{0, 2, 4, 6}));
  EXPECT_TRUE(dims[2].values[1].is_number_integer());  // an integer option gets integers
  const auto log = space(R"({"vt_match_threshold": {"min": 0.01, "max": 1, "log": true, "count": 3}})");
  ASSERT_EQ(log[0].values.size(), 3u);
  EXPECT_DOUBLE_EQ(log[0].values[0].get<double>(), 0.01);
  EXPECT_NEAR(log[0].values[1].get<double>(), 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(log[0].values[2].get<double>(), 1.0);
  EXPECT_EQ(space(R"({"vt_shift_match": [3, 3, 1]})")[0].values, (std::vector<Json>{3, 1}));  // repeats dropped
  // (0.3 - 0.1) / 0.1 is 1.9999999999999998 and 0.1 + 2 * 0.1 is 0.30000000000000004: the range still ends at 0.3.
  EXPECT_EQ(space(R"({"vt_match_threshold": {"min": 0.1, "max": 0.3, "step": 0.1}})")[0].values,
            (std::vector<Json>{0.1, 0.2, 0.3}));
  // A max finer than 12 digits is still the last value itself, not 0.3.
  EXPECT_EQ(space(R"({"vt_match_threshold": {"min": 0.1, "max": 0.30000000000001, "step": 0.1}})")[0].values,
            (std::vector<Json>{0.1, 0.2, 0.30000000000001}));
  // Computed values at 12 significant digits: 0.02 + 5 * 0.02 is 0.12000000000000001 in doubles.
  const auto tidy = space(R"({"vt_match_threshold": {"min": 0.02, "max": 0.2, "step": 0.02}})")[0].values;
  ASSERT_EQ(tidy.size(), 10u);
  EXPECT_EQ(tidy[5].get<double>(), 0.12);
  EXPECT_EQ(tidy[6].get<double>(), 0.14);
  EXPECT_EQ(log[0].values[1].get<double>(), 0.1);
}

TEST(SearchSpace, NonsenseIsAConfigErrorNamingTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"vt_treshold": [0.1]})", "unknown option 'vt_treshold'; valid options: image_crop_x_max"},
      {R"({"vt_match_threshold": ["a"]})", "'vt_match_threshold': \"a\" is of the wrong type"},
      {R"({"vt_shift_match": [0.5]})", "'vt_shift_match': 0.5 is of the wrong type"},
      {R"({"vt_panoramic": {"min": 0, "max": 1, "step": 1}})", "'vt_panoramic': a range needs a numeric option"},
      {R"({"vt_match_threshold": []})", "'vt_match_threshold': empty list"},
      {R"({"vt_match_threshold": {"min": 0.2, "max": 0.1, "step": 0.1}})", "empty range (min 0.2 > max 0.1)"},
      {R"({"vt_match_threshold": {"min": 0.1, "max": 0.2, "step": 0}})", "'step' is zero"},
      {R"({"vt_match_threshold": {"min": 0.1, "max": 0.2, "step": -0.1}})", "'step' -0.1 has the wrong sign"},
      {R"({"vt_match_threshold": {"min": 0.1, "max": 0.2, "log": true, "count": 0}})", "'count' must be a whole number >= 1"},
      {R"({"vt_match_threshold": {"min": 0, "max": 0.2, "log": true, "count": 3}})", "a log range needs min > 0"},
      {R"({"vt_match_threshold": {"min": 0.1, "max": 0.2}})", "missing 'step'"},
      {R"({"vt_match_threshold": {"min": 0.1, "max": 0.2, "stride": 1}})", "unknown range key 'stride'"},
      {R"({"vt_match_threshold": 0.1})", "expected a list or a range object"},
      {R"({})", "the search space is empty"},
      {R"([1])", "expected a JSON object"},
  };
  for (const auto& [text, message] : cases) {
    try {
      space(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kConfig) << text;
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << text << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("space.json: ", 0), 0u) << e.what();
    }
  }
}

TEST(Trials, TheGridVariesTheLastKeyFastestAndARandomDrawIsDistinctAndSeeded) {
  const auto dims = space(R"({"vt_match_threshold": [0.05, 0.1], "vt_shift_match": [0, 2, 4]})");
  const std::vector<Trial> grid = gridTrials(dims);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[1].params, Json::parse(R"({"vt_match_threshold": 0.05, "vt_shift_match": 2})"));
  EXPECT_EQ(grid[3].params, Json::parse(R"({"vt_match_threshold": 0.1, "vt_shift_match": 0})"));
  for (size_t i = 0; i < grid.size(); ++i) EXPECT_EQ(grid[i].index, i);
  const std::vector<Trial> a = randomTrials(dims, 4, 7), b = randomTrials(dims, 4, 7), c = randomTrials(dims, 4, 8);
  ASSERT_EQ(a.size(), 4u);
  std::set<size_t> seen;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, b[i].index);
    EXPECT_EQ(a[i].params, grid[a[i].index].params);  // a grid point, with its grid index
    seen.insert(a[i].index);
  }
  EXPECT_EQ(seen.size(), 4u);  // distinct
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) differs |= a[i].index != c[i].index;
  EXPECT_TRUE(differs);  // another seed, another draw
  // The draw is a partial Fisher-Yates shuffle of 0..5 by mt19937_64(7) % remaining.
  std::mt19937_64 engine(7);
  std::vector<size_t> order = {0, 1, 2, 3, 4, 5};
  for (size_t i = 0; i < 4; ++i) {
    std::swap(order[i], order[i + engine() % (6 - i)]);
    EXPECT_EQ(a[i].index, order[i]) << i;
  }
  EXPECT_EQ(randomTrials(dims, 100, 7).size(), 6u);  // at most the whole grid
}

TEST(Shards, AreDisjointAndCoverTheTrialsAndBadSpecsAreRefused) {
  const std::vector<Trial> trials = randomTrials(space(R"({"vt_shift_match": {"min": 0, "max": 9, "step": 1}})"), 10, 3);
  std::multiset<size_t> all;
  for (size_t i = 1; i <= 3; ++i) {
    const Shard s = parseShard(std::to_string(i) + "/3");
    for (const Trial& t : shardOf(trials, s)) all.insert(t.index);
  }
  EXPECT_EQ(all.size(), 10u);
  EXPECT_EQ(std::set<size_t>(all.begin(), all.end()).size(), 10u);
  EXPECT_EQ(shardOf(trials, parseShard("1/3")).size(), 4u);  // positions 0, 3, 6, 9
  EXPECT_EQ(shardOf(trials, parseShard("1/3"))[1].index, trials[3].index);
  for (const char* bad : {"3/2", "0/0", "-1/4", "0/4", "1/0", "a/b", "1/", "/2", "2", "1/2/3", "1 /2"}) {
    try {
      parseShard(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--shard '") + bad + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(parseShard("2/2").index, 2u);
}

// A sweep as `ratvision tune` writes it: a grid of 2 x 2 points.
Json validSweep() {
  return Json::parse(R"({"descriptor": "intensity_profile", "base_options": {"vt_match_threshold": 0.1, "vt_shift_match": 4},
                         "space": {"vt_match_threshold": [0.05, 0.1], "vt_shift_match": [2, 5]},
                         "dataset": {"source": "synthetic"}, "metric": "auc", "mode": "retrieval", "strategy": "grid",
                         "seed": null, "trials": null, "min_gap": 50, "store": "fast"})");
}

std::vector<SearchDimension> sweepDims() {
  const Json sweep = validSweep();
  std::vector<SearchDimension> dims;
  for (const auto& [k, v] : sweep["space"].items()) dims.push_back({k, v.get<std::vector<Json>>()});
  return dims;
}

std::string sweepLine(const Json& sweep = validSweep(), const std::string& shard = "1/1") {
  return Json{{"shard", shard}, {"sweep", sweep}}.dump();
}

std::string trialOf(size_t index, double auc = 0.5) {
  return trialLine(gridTrial(sweepDims(), index), Json{{"auc", auc}, {"tp", 3}, {"max_f1", nullptr}}, 1.25);
}

// The error readTrialLog gives for a log of `text` (an empty string when it reads).
std::string logError(const std::string& text, ErrorKind* kind = nullptr) {
  const auto path = testing::writeFile("trials.jsonl", text);
  try {
    readTrialLog(path);
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "";
}

TEST(TrialLog, ReadsTheSweepAndTrialsAndDropsALineCutShort) {
  const auto path = testing::tmpRoot() / "trials.jsonl";
  Trial t{5, Json::parse(R"({"vt_shift_match": 2})")};
  const std::string line = trialLine(t, Json{{"auc", 0.5}}, 1.25);
  EXPECT_EQ(line, R"({"metrics":{"auc":0.5},"params":{"vt_shift_match":2},"seconds":1.25,"trial":5})");
  const std::string sweep = sweepLine(validSweep(), "2/3"), one = trialOf(1), three = trialOf(3);
  std::ofstream(path, std::ios::binary) << sweep << "\n" << one << "\n" << three << "\n" << three.substr(0, 20);
  const TrialLog log = readTrialLog(path);
  EXPECT_EQ(log.sweep, validSweep());
  EXPECT_EQ(log.shard, "2/3");
  ASSERT_EQ(log.dims.size(), 2u);  // the space rebuilt from the sweep
  EXPECT_EQ(log.dims[1].key, "vt_shift_match");
  EXPECT_EQ(log.dims[1].values, (std::vector<Json>{2, 5}));
  ASSERT_EQ(log.trials.size(), 2u);
  EXPECT_EQ(log.trials[1]["trial"], 3);
  EXPECT_TRUE(log.dropped_partial);
  EXPECT_EQ(log.valid_bytes, sweep.size() + 1 + one.size() + 1 + three.size() + 1);
  std::ofstream(path, std::ios::binary) << sweep << "\n" << one << "\n";
  EXPECT_FALSE(readTrialLog(path).dropped_partial);
  // A log written before shards were recorded: no shard.
  std::ofstream(path, std::ios::binary) << Json{{"sweep", validSweep()}}.dump() << "\n" << one << "\n";
  EXPECT_EQ(readTrialLog(path).shard, "");
  // A broken line before the last is not a kill's leftover: an input error.
  ErrorKind kind = ErrorKind::kOutput;
  const std::string e = logError(sweep + "\n{\"trial\": 1\n" + one + "\n", &kind);
  EXPECT_EQ(kind, ErrorKind::kInput);
  EXPECT_EQ(e.rfind(path.string() + ":2: invalid JSON", 0), 0u) << e;
}

TEST(TrialLog, EveryDamagedLineIsAnInputErrorNamingFileLineAndField) {
  const std::string s = sweepLine() + "\n";
  const auto sweepWith = [](const char* key, const Json& v) {
    Json sw = validSweep();
    if (v.is_discarded()) sw.erase(key); else sw[key] = v;
    return sweepLine(sw) + "\n";
  };
  const Json kErase(Json::value_t::discarded);
  const std::pair<std::string, std::string> cases[] = {
      {s + std::string(200'000, '[') + "\n", ":2: JSON nested deeper than 64 levels"},
      {s + "[1, 2]\n", ":2: not a trial line"},
      {s + "7\n", ":2: not a trial line"},
      {s + R"({"trial": 1, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 5}, "metrics": [1], "seconds": 1})" "\n",
       ":2: 'metrics' must be an object, got [1]"},
      {s + R"({"trial": 1, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 5}, "metrics": {"auc": "high"}, "seconds": 1})" "\n",
       ":2: metrics 'auc' must be a number or null, got \"high\""},
      {s + R"({"trial": 1, "params": "vt_shift_match=5", "metrics": {}, "seconds": 1})" "\n", ":2: 'params' must be an object"},
      {s + R"({"trial": 1, "params": {"vt_match_threshold": 0.05}, "metrics": {}, "seconds": 1})" "\n",
       ":2: params lack 'vt_shift_match' of the sweep's space"},
      {s + R"({"trial": 1, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 5, "vt_overlap": "full"}, "metrics": {}, "seconds": 1})" "\n",
       ":2: params 'vt_overlap' is not a key of the sweep's space"},
      {s + trialOf(0) + "\n" + R"({"trial": 1, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 2}, "metrics": {}, "seconds": 1})" "\n",
       ":3: params are not grid point 1 of the sweep's space: 'vt_shift_match' is 2, the grid has 5"},
      {s + R"({"trial": 4, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 2}, "metrics": {}, "seconds": 1})" "\n",
       ":2: trial 4 is outside the sweep's grid of 4 points"},
      {s + R"({"trial": -1, "params": {}, "metrics": {}, "seconds": 1})" "\n", ":2: 'trial' must be an unsigned integer, got -1"},
      {s + R"({"trial": 1.5, "params": {}, "metrics": {}, "seconds": 1})" "\n", ":2: 'trial' must be an unsigned integer"},
      {s + R"({"params": {}, "metrics": {}, "seconds": 1})" "\n", ":2: missing 'trial'"},
      {s + R"({"trial": 1, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 5}, "metrics": {}, "seconds": "1"})" "\n",
       ":2: 'seconds' must be a number"},
      {s + R"({"trial": 1, "trial": 2, "params": {}, "metrics": {}, "seconds": 1})" "\n", ":2: key 'trial' given twice in one object"},
      {s + R"({"trial": 1, "params": {}, "metrics": {}, "seconds": 1, "note": 0})" "\n", ":2: unknown field 'note'"},
      {s + trialOf(1) + "\n" + trialOf(2) + "\n" + trialOf(1) + "\n", ":4: trial 1 is given twice (lines 2 and 4)"},
      {s + R"({"trial": 1, "params": {"vt_match_threshold": 0.05, "vt_shift_match": 5}, "metrics": {"auc": 1e999}, "seconds": 1})" "\n",
       ":2: invalid JSON"},
      {sweepWith("mode", 3), ":1: sweep field 'mode' must be \"retrieval\" or \"learning\", got 3"},
      {sweepWith("metric", "auroc"), ":1: sweep field 'metric' must be one of auc"},
      {sweepWith("strategy", Json::array()), ":1: sweep field 'strategy' must be"},
      {sweepWith("descriptor", 1), ":1: sweep field 'descriptor' must be a string"},
      {sweepWith("base_options", "none"), ":1: sweep field 'base_options' must be an object"},
      {sweepWith("dataset", kErase), ":1: missing sweep field 'dataset'"},
      {sweepWith("space", kErase), ":1: missing sweep field 'space'"},
      {sweepWith("space", Json::object()), ":1: sweep field 'space' must be an object of option: [values]"},
      {sweepWith("space", {{"vt_shift_match", 5}}), ":1: sweep space 'vt_shift_match' must be a non-empty list"},
      {sweepWith("space", {{"vt_shift_match", Json::array({Json::array({1})})}}), ":1: sweep space 'vt_shift_match': [1] is not an option value"},
      {sweepWith("space", {{"vt_overlap", Json::array({"full"})}}), ":1: sweep space 'vt_overlap' is not an option of the sweep's base_options"},
      {sweepWith("seed", "7"), ":1: sweep field 'seed' must be an unsigned integer or null"},
      {sweepWith("min_gap", 0.5), ":1: sweep field 'min_gap' must be an integer or null"},
      {sweepLine(validSweep(), "3/2") + "\n", ":1: 'shard' must be \"i/N\" with 1 <= i <= N, got \"3/2\""},
      {R"({"sweep": [1]})" "\n", ":1: 'sweep' must be an object, got [1]"},
      {R"({"trial": 0})" "\n", ":1: the first line must be the sweep"},
      {R"({"sweep": {}, "extra": 1})" "\n", ":1: unknown field 'extra' in the sweep line"},
      {sweepLine().substr(0, 30), ":1: the sweep line is cut short"},
      {"", ": empty (not even the sweep line"},
  };
  const std::string file = (testing::tmpRoot() / "trials.jsonl").string();
  for (const auto& [text, message] : cases) {
    ErrorKind kind = ErrorKind::kOutput;
    const std::string e = logError(text, &kind);
    EXPECT_EQ(kind, ErrorKind::kInput) << message << ": " << e;
    EXPECT_EQ(e.rfind(file, 0), 0u) << e;
    EXPECT_NE(e.find(file + message), std::string::npos) << "want " << message << "\n got " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // The space of a sweep is held to the grid limit too.
  Json big = validSweep();
  big["space"]["vt_match_threshold"] = Json::array();
  for (int i = 0; i < 1001; ++i) big["space"]["vt_match_threshold"].push_back(i);
  big["space"]["vt_shift_match"] = Json::array();
  for (int i = 0; i < 1000; ++i) big["space"]["vt_shift_match"].push_back(i);
  EXPECT_NE(logError(sweepLine(big) + "\n").find(":1: the sweep's space: search space:"), std::string::npos);
}

TEST(TrialLog, NoRegularFileNoLog) {
  const fs::path dir = testing::tmpRoot() / "log_folder";
  fs::create_directories(dir / "trials.jsonl");
  const auto refused = [](const fs::path& p, const std::string& message) {
    try {
      readTrialLog(p);
      ADD_FAILURE() << p << " was read";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_EQ(std::string(e.what()), p.string() + message);
    }
  };
  refused(dir / "trials.jsonl", ": is a directory");
  refused(dir / "absent.jsonl", ": no such file");
  // A FIFO without a writer is refused at once, not read forever.
  const fs::path fifo = dir / "fifo.jsonl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  refused(fifo, ": is not a regular file (a pipe or a device)");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

// Seconds `f` takes.
template <class F>
double secondsOf(F f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string configError(const char* text) {
  try {
    space(text);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig) << e.what();
    return e.what();
  }
  return "";
}

TEST(SearchSpace, IsCountedFromItsDescriptionBeforeAnyValueIsMade) {
  std::string e;
  // 1e12 log values: refused before one is made (an out-of-memory before).
  EXPECT_LT(secondsOf([&] { e = configError(R"({"vt_match_threshold": {"min": 0.001, "max": 1, "log": true, "count": 1e12}})"); }), 0.5);
  EXPECT_EQ(e, "space.json: 'vt_match_threshold': 1000000000000 values, more than the limit of 1000000 (a search space describes at most that many trials)");
  EXPECT_LT(secondsOf([&] { e = configError(R"({"vt_match_threshold": {"min": 0, "max": 1, "step": 1e-7}})"); }), 0.5);
  EXPECT_EQ(e.rfind("space.json: 'vt_match_threshold': 100000", 0), 0u) << e;  // 10^7 and one, give or take rounding
  EXPECT_NE(e.find(" values, more than the limit of 1000000"), std::string::npos) << e;
  e = configError(R"({"vt_match_threshold": {"min": 0, "max": 1, "step": 1e-300}})");  // a count beyond any integer
  EXPECT_EQ(e.rfind("space.json: 'vt_match_threshold': 1e+300 values, more than the limit", 0), 0u) << e;
  // A grid of 10 million points: refused naming the count and the sizes.
  EXPECT_LT(secondsOf([&] {
              e = configError(R"({"vt_shift_match": {"min": 0, "max": 9999, "step": 1}, "vt_match_threshold": {"min": 0.001, "max": 1, "step": 0.001}})");
            }),
            2.0);
  EXPECT_EQ(e, "space.json: search space: 1000 vt_match_threshold x 10000 vt_shift_match: 10000000 trials, more than the limit of 1000000 (a search space describes at most that many trials)");
  // At the limit it works; de-duplicating 500,000 values is a set, not a quadratic scan.
  const auto dims = space(R"({"vt_shift_match": {"min": 0, "max": 999, "step": 1}, "vt_match_threshold": {"min": 0.001, "max": 1, "step": 0.001}})");
  EXPECT_EQ(gridSize(dims), 1'000'000u);
  std::vector<SearchDimension> fine;
  EXPECT_LT(secondsOf([&] { fine = space(R"({"vt_match_threshold": {"min": 0, "max": 1, "step": 5e-6}})"); }), 5.0);
  EXPECT_EQ(fine[0].values.size(), 200'001u);
  EXPECT_EQ(space(R"({"vt_shift_match": [3, 1, 3.0, 1, 2]})")[0].values, (std::vector<Json>{3, 1, 2}));
}

TEST(Trials, TheSparseDrawIsTheDenseFisherYatesShuffle) {
  const auto dims = space(R"({"vt_shift_match": {"min": 0, "max": 999, "step": 1}})");
  for (const uint64_t seed : {1ull, 7ull, 18446744073709551615ull}) {
    std::mt19937_64 engine(seed);
    std::vector<size_t> order(1000);
    std::iota(order.begin(), order.end(), size_t{0});
    const std::vector<size_t> drawn = randomIndices(dims, 600, seed);
    ASSERT_EQ(drawn.size(), 600u);
    for (size_t i = 0; i < 600; ++i) {
      std::swap(order[i], order[i + engine() % (1000 - i)]);
      ASSERT_EQ(drawn[i], order[i]) << "seed " << seed << " draw " << i;
    }
  }
  // A few trials of the largest grid: only they are made.
  const auto big = space(R"({"vt_shift_match": {"min": 0, "max": 999, "step": 1}, "vt_match_threshold": {"min": 0.001, "max": 1, "step": 0.001}})");
  EXPECT_LT(secondsOf([&] { EXPECT_EQ(randomTrials(big, 5, 3).size(), 5u); }), 0.5);
  const std::vector<size_t> all = {0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(shardOf(all, Shard{2, 3}), (std::vector<size_t>{1, 4}));
  EXPECT_EQ(shardText(Shard{2, 3}), "2/3");
}

}  // namespace
}  // namespace ratvision::eval
