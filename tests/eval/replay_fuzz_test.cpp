// Mutated replay CSVs (`slam --replay`): bit flips, truncation, removed and
// duplicated rows and bytes, huge, negative and non-finite numbers, empty
// lines; fixed seed. Each is read with readReplayCsv and, when accepted, run
// through a back end and the experience map as `slam` runs it. Every
// outcome is a run or one RatVision error, on one line, naming the replay
// file (and the line, when a row is at fault); never another exception.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "eval/result_files.h"
#include "eval/slam_run.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {

// 30 frames: new views, a revisit of 0..4, blank frames, turning.
std::string validReplay() {
  std::string s = "frame,template,vtrans,vrot\n";
  for (int f = 0; f < 30; ++f) {
    const std::string tmpl = f % 7 == 6 ? "blank" : std::to_string(f < 20 ? f - f / 7 : (f - 20) % 5);
    s += std::to_string(f) + "," + tmpl + "," + (f % 3 ? "1.5" : "0.25") + "," + (f % 2 ? "0.1" : "-0.03") + "\n";
  }
  return s;
}

const char* const kNumbers[] = {"1e308", "-1e308", "1e300", "-1", "-0", "nan", "-nan", "inf", "1e6", "1000001",
                                "4294967295", "4294967296", "18446744073709551616", "1e-320", "0x10", "+1",
                                " 1", "1 ", "", "9999999999999999999999999"};

// s with `what` inserted at `at` (built anew: GCC 12's -Wrestrict misreads
// std::string::insert of short literals).
std::string splice(const std::string& s, size_t at, const std::string& what) {
  std::string out;
  out.reserve(s.size() + what.size());
  out.append(s, 0, at).append(what).append(s, at, std::string::npos);
  return out;
}

std::string exponent(size_t e) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "e%zu", e);
  return buf;
}

std::string mutate(const std::string& base, std::mt19937& rng) {
  std::string s = base;
  std::vector<size_t> starts{0};  // line starts
  for (size_t i = 0; i + 1 < s.size(); ++i)
    if (s[i] == '\n') starts.push_back(i + 1);
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % n); };
  auto lineRange = [&](size_t l, size_t& a, size_t& b) {
    a = starts[l];
    b = s.find('\n', a);
    b = b == std::string::npos ? s.size() : b + 1;
  };
  const int ops = 1 + static_cast<int>(rng() % 3);
  for (int op = 0; op < ops && !s.empty(); ++op) {
    starts.assign(1, 0);
    for (size_t i = 0; i + 1 < s.size(); ++i)
      if (s[i] == '\n') starts.push_back(i + 1);
    size_t a, b;
    switch (rng() % 10) {
      case 0: s[pick(s.size())] ^= static_cast<char>(1u << (rng() % 8)); break;  // bit flip
      case 1: s.resize(pick(s.size())); break;                                   // truncation
      case 2: {  // a field replaced by an awkward number
        lineRange(pick(starts.size()), a, b);
        std::vector<size_t> commas;
        for (size_t i = a; i < b; ++i)
          if (s[i] == ',' || s[i] == '\n') commas.push_back(i);
        if (commas.empty()) break;
        const size_t k = pick(commas.size());
        const size_t from = k == 0 ? a : commas[k - 1] + 1, to = commas[k];
        s.replace(from, to - from, kNumbers[pick(std::size(kNumbers))]);
        break;
      }
      case 3:  // a row duplicated
        lineRange(pick(starts.size()), a, b);
        s = splice(s, b, s.substr(a, b - a));
        break;
      case 4:  // a row removed
        lineRange(pick(starts.size()), a, b);
        s.erase(a, b - a);
        break;
      case 5: s = splice(s, pick(s.size() + 1), "\n"); break;  // an empty line or a split row
      case 6: s = splice(s, pick(s.size() + 1), std::string(1, static_cast<char>(rng() % 256))); break;
      case 7: s.erase(pick(s.size()), 1 + pick(4)); break;
      case 8:  // every speed of a row scaled up
        lineRange(pick(starts.size()), a, b);
        s = splice(s, b > a ? b - 1 : a, exponent(1 + pick(308)));
        break;
      case 9: {  // a row's speed a large number the reader accepts
        const size_t l = 1 + pick(starts.size() > 1 ? starts.size() - 1 : 1);
        if (l >= starts.size()) break;
        lineRange(l, a, b);
        const size_t comma = s.rfind(',', b - 1);
        if (comma == std::string::npos || comma < a) break;
        const char* const kFast[] = {"999999", "-1e6", "1e5", "-3e4", "50", "12"};
        const size_t prev = s.rfind(',', comma - 1);
        if (prev == std::string::npos || prev < a) break;
        s = s.substr(0, prev + 1) + kFast[pick(std::size(kFast))] + s.substr(comma);
        break;
      }
    }
  }
  return s;
}

TEST(ReplayFuzz, EveryMutationRunsOrIsOneErrorNamingTheFile) {
  const std::string base = validReplay();
  const SlamSettings settings = parseSlamSettings(Json::object(), "defaults", "defaults");
  const auto path = testing::writeFile("fuzz_replay.csv", base);
  ASSERT_EQ(readReplayCsv(path).size(), 30u);
  std::mt19937 rng(20);
  size_t ran = 0, refused_reading = 0, refused_running = 0;
  const int kCases = 5000;
  for (int i = 0; i < kCases; ++i) {
    const std::string text = mutate(base, rng);
    testing::writeFile("fuzz_replay.csv", text);
    const std::string backend = i % 2 ? "cuf" : "posecells";
    bool read = false;
    try {
      const std::vector<ReplayRow> rows = readReplayCsv(path);
      read = true;
      const SlamRun run = runBackend(rows, backend, settings, 0.1, 5, path.string());
      for (const auto& e : run.experiences) {
        ASSERT_TRUE(std::isfinite(e.map.x) && std::isfinite(e.map.y) && std::isfinite(e.map.theta))
            << "case " << i << ":\n" << text;
      }
      ++ran;
    } catch (const Error& e) {
      const std::string m = e.what();
      ++(read ? refused_running : refused_reading);
      ASSERT_EQ(m.find('\n'), std::string::npos) << "case " << i << ": " << m;
      ASSERT_EQ(m.rfind(path.string() + ":", 0), 0u) << "case " << i << ": " << m << "\n" << text;
      if (read) {  // a row's fault: file:line:
        const size_t colon = m.find(':', path.string().size() + 1);
        ASSERT_NE(colon, std::string::npos) << m;
        const std::string line = m.substr(path.string().size() + 1, colon - path.string().size() - 1);
        ASSERT_FALSE(line.empty()) << m;
        ASSERT_EQ(line.find_first_not_of("0123456789"), std::string::npos) << "case " << i << ": " << m;
      }
      ASSERT_LT(m.size(), 400u) << m;
    } catch (const std::exception& e) {
      FAIL() << "case " << i << ": not a RatVision error: " << e.what() << "\n" << text;
    }
  }
  // The mutations reach every outcome.
  EXPECT_GT(ran, 300u);
  EXPECT_GT(refused_reading, 2000u);
  std::printf("%zu ran, %zu refused reading, %zu refused running\n", ran, refused_reading, refused_running);
}

}  // namespace
}  // namespace ratvision::eval
