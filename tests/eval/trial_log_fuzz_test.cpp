// Fuzzing the one reader of trials.jsonl (tune resume, tune merge, table,
// report): 5,000 mutations of a valid log, fixed seed. Every
// outcome is a log that keeps the reader's promises or one RatVision error
// on one line; never another exception, never a crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/output_folder.h"
#include "eval/table.h"
#include "eval/tune.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {
namespace fs = std::filesystem;

// A valid log: a 3 x 2 x 2 grid of intensity-profile options, 12 trials of
// which 9 are finished, in the order a run with threads writes them.
std::string validLog() {
  const Json sweep = Json::parse(R"({"descriptor": "intensity_profile",
      "base_options": {"vt_match_threshold": 0.1, "vt_shift_match": 4, "vt_overlap": "central"},
      "space": {"vt_match_threshold": [0.05, 0.075, 0.1], "vt_shift_match": [2, 5], "vt_overlap": ["central", "full"]},
      "dataset": {"source": "synthetic", "synthetic": {"width": 160, "height": 120}},
      "metric": "auc", "mode": "retrieval", "strategy": "random", "seed": 7, "trials": 9, "min_gap": 50, "store": "fast"})");
  std::vector<SearchDimension> dims;
  for (const auto& [k, v] : sweep["space"].items()) dims.push_back({k, v.get<std::vector<Json>>()});
  std::string log = Json{{"shard", "1/1"}, {"sweep", sweep}}.dump() + "\n";
  double seconds = 0.5;
  for (const Trial& t : randomTrials(dims, 9, 7)) {
    const Json metrics = {{"auc", 0.5 + 0.01 * static_cast<double>(t.index)}, {"r_at_100p", 0.25}, {"recall_at_1", nullptr},
                          {"max_f1", 0.625}, {"f1", 0.4}, {"precision", 0.5}, {"recall", 0.375}, {"tp", 3}, {"fp", 3},
                          {"fn", 5}, {"templates", 40}};
    log += trialLine(t, metrics, seconds += 1.25) + "\n";
  }
  return log;
}

// Where the numbers (their first digit), the strings (their quotes) and
// the lines (their first character) of `s` start.
std::vector<size_t> positions(const std::string& s, char kind) {
  const auto digit = [&](size_t i) { return std::isdigit(static_cast<unsigned char>(s[i])) != 0; };
  std::vector<size_t> out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (kind == '0' && digit(i) && (i == 0 || !(digit(i - 1) || s[i - 1] == '.' || s[i - 1] == 'e' || s[i - 1] == '-'))) out.push_back(i);
    if (kind == '"' && s[i] == '"') out.push_back(i);
    if (kind == '\n' && (i == 0 || s[i - 1] == '\n')) out.push_back(i);
  }
  if (out.empty()) out.push_back(0);
  return out;
}

std::string mutate(const std::string& log, std::mt19937_64& rng) {
  std::string s = log;
  const auto pick = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>(rng() % n); };
  static const char* kValues[] = {"1e999", "-1e999", "18446744073709551616", "-1", "1e308", "-0", "0.5", "\"x\"",
                                  "[]", "{}", "null", "true", "\"\"", "[1,2]", "{\"a\":1}", "99999999999999999999999"};
  switch (pick(10)) {
    case 0: {  // flip 1 to 4 bits
      if (s.empty()) break;
      for (size_t k = 0, n = 1 + pick(4); k < n; ++k) s[pick(s.size())] ^= static_cast<char>(1 << pick(8));
      break;
    }
    case 1:  // truncate anywhere
      s.resize(pick(s.size() + 1));
      break;
    case 2: {  // remove a range
      const size_t a = pick(s.size()), n = 1 + pick(40);
      s.erase(a, n);
      break;
    }
    case 3: {  // duplicate a range in place
      const size_t a = pick(s.size()), n = 1 + pick(60);
      s.insert(a, s.substr(a, n));
      break;
    }
    case 4: {  // deep nesting: at a value, or a whole line of it
      const size_t depth = pick(3) == 0 ? 200'000 : 60 + pick(10);
      const std::string deep = std::string(depth, '[') + std::string(pick(2) ? depth : 0, ']');
      if (pick(2)) {
        const auto lines = positions(s, '\n');
        s.insert(lines[pick(lines.size())], deep + "\n");
      } else {
        s.insert(pick(s.size()), deep);
      }
      break;
    }
    case 5: {  // a number replaced by a huge, negative or wrong-typed value
      const auto numbers = positions(s, '0');
      const size_t a = numbers[pick(numbers.size())];
      size_t b = a;
      while (b < s.size() && (std::isdigit(static_cast<unsigned char>(s[b])) || s[b] == '.' || s[b] == 'e' || s[b] == '-')) ++b;
      s.replace(a, b - a, kValues[pick(std::size(kValues))]);
      break;
    }
    case 6: {  // a string replaced by a value of another type
      const auto quotes = positions(s, '"');
      if (quotes.size() < 2) break;
      const size_t q = pick(quotes.size() - 1);
      s.replace(quotes[q], quotes[q + 1] - quotes[q] + 1, kValues[pick(std::size(kValues))]);
      break;
    }
    case 7: {  // a line duplicated, moved or removed
      const auto lines = positions(s, '\n');
      const size_t l = pick(lines.size());
      const size_t end = s.find('\n', lines[l]);
      const std::string line = s.substr(lines[l], end == std::string::npos ? std::string::npos : end - lines[l] + 1);
      if (pick(2)) s.erase(lines[l], line.size());
      s.insert(std::min(s.size(), lines[pick(lines.size())]), line);
      break;
    }
    case 8:  // tab-separated or carriage-returned lines, a trailing empty line
      s.insert(pick(s.size()), pick(2) ? "\t" : (pick(2) ? "\r\n" : "\n\n"));
      break;
    default: {  // a random byte inserted
      s.insert(s.begin() + static_cast<std::ptrdiff_t>(pick(s.size())), static_cast<char>(pick(256)));
      break;
    }
  }
  return s;
}

TEST(TrialLogFuzz, EveryMutationIsAValidLogOrOneInputError) {
  const std::string valid = validLog();
  const fs::path folder = testing::tmpRoot() / "fuzz_tune";
  fs::create_directories(folder);
  testing::writeFile("fuzz_tune/" + std::string(kRunMarker), R"({"id":"1","command":"tune"})");
  ASSERT_EQ(readTrialLog(testing::writeFile("fuzz_tune/trials.jsonl", valid)).trials.size(), 9u);
  std::mt19937_64 rng(20);
  size_t read = 0, refused = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 5000; ++i) {
    std::string text = mutate(valid, rng);
    if (rng() % 4 == 0) text = mutate(text, rng);  // and sometimes twice
    const fs::path path = testing::writeFile("fuzz_tune/trials.jsonl", text);
    try {
      const TrialLog log = readTrialLog(path);
      ++read;
      // What was read keeps the promises every caller relies on.
      ASSERT_TRUE(log.sweep.is_object());
      for (const Json& t : log.trials) {
        const size_t index = t.at("trial").get<size_t>();
        ASSERT_EQ(t.at("params"), gridTrial(log.dims, index).params) << text;
        for (const auto& [k, v] : t.at("metrics").items()) ASSERT_TRUE(v.is_number() || v.is_null()) << text;
        ASSERT_TRUE(t.at("seconds").is_number());
      }
    } catch (const Error& e) {
      ++refused;
      const std::string what = e.what();
      ASSERT_EQ(e.kind(), ErrorKind::kInput) << what;
      ASSERT_EQ(what.rfind(path.string(), 0), 0u) << what;  // names the file
      ASSERT_EQ(what.find('\n'), std::string::npos) << what;
      ASSERT_LT(what.size(), 600u) << what;
    } catch (const std::exception& e) {
      FAIL() << "not a RatVision error: " << e.what() << "\nfor the log\n" << text.substr(0, 2000);
    }
    // `table`'s reader of the same folder: success or a RatVision error too.
    if (i % 10 == 0) {
      try {
        readRunFolder(folder);
      } catch (const Error& e) {
        ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      } catch (const std::exception& e) {
        FAIL() << "table: not a RatVision error: " << e.what() << "\nfor the log\n" << text.substr(0, 2000);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("5000 mutations: %zu read, %zu refused, %.2f s\n", read, refused, seconds);
  EXPECT_GT(read, 100u);  // the mutations do not all break the log: what reads is checked above
  EXPECT_GT(refused, 2000u);
}

}  // namespace
}  // namespace ratvision::eval
