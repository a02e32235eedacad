#include "eval/tune.h"

#include <gtest/gtest.h>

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

TEST(TrialLog, ReadsTheSweepAndTrialsAndDropsALineCutShort) {
  const auto path = testing::tmpRoot() / "trials.jsonl";
  Trial t{5, Json::parse(R"({"vt_shift_match": 2})")};
  const std::string sweep = R"({"sweep": {"metric": "auc"}})";
  const std::string line = trialLine(t, Json{{"auc", 0.5}}, 1.25);
  EXPECT_EQ(line, R"({"metrics":{"auc":0.5},"params":{"vt_shift_match":2},"seconds":1.25,"trial":5})");
  std::ofstream(path, std::ios::binary) << sweep << "\n" << line << "\n" << line.substr(0, 20);
  const TrialLog log = readTrialLog(path);
  EXPECT_EQ(log.sweep, Json::parse(R"({"metric": "auc"})"));
  ASSERT_EQ(log.trials.size(), 1u);
  EXPECT_EQ(log.trials[0]["trial"], 5);
  EXPECT_TRUE(log.dropped_partial);
  EXPECT_EQ(log.valid_bytes, sweep.size() + 1 + line.size() + 1);
  std::ofstream(path, std::ios::binary) << sweep << "\n" << line << "\n";
  EXPECT_FALSE(readTrialLog(path).dropped_partial);
  EXPECT_TRUE(readTrialLog(testing::tmpRoot() / "absent.jsonl").sweep.is_null());
  // A broken line before the last is not a kill's leftover: an input error.
  std::ofstream(path, std::ios::binary) << sweep << "\n{\"trial\": 1\n" << line << "\n";
  try {
    readTrialLog(path);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find(path.string() + ":2: not a JSON line"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ratvision::eval
