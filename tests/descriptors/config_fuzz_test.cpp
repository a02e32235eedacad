// Mutated built-in presets through loadConfigFile and Descriptor::create:
// every outcome is a descriptor or a short one-line ratvision::Error.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/file_io.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "tests/support/temp_dir.h"

namespace ratvision::descriptors {
namespace {

constexpr uint32_t kSeed = 20240611;
constexpr int kIterationsPerPreset = 500;
// The message up to its fixed list of valid names ("; valid keys: ...",
// which for ft_profile alone is ~450 characters) is at most this long.
constexpr size_t kMaxMessage = 300;

struct PresetText {
  std::string name;
  std::string text;
};

// config/*.json, sorted by name, as the files are.
std::vector<PresetText> presetTexts() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(RATVISION_CONFIG_DIR))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<PresetText> out;
  for (const auto& f : files) out.push_back({f.stem().string(), readTextFile(f)});
  return out;
}

class Mutator {
 public:
  explicit Mutator(uint32_t seed) : rng_(seed) {}

  /// One or two random mutations of `s`.
  std::string mutate(std::string s) {
    const int n = 1 + below(2);
    for (int i = 0; i < n; ++i) s = mutateOnce(std::move(s));
    return s;
  }

 private:
  int below(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  size_t upTo(size_t n) { return std::uniform_int_distribution<size_t>(0, n)(rng_); }
  template <class T>
  const T& pick(const std::vector<T>& v) { return v[static_cast<size_t>(below(static_cast<int>(v.size())))]; }

  std::string mutateOnce(std::string s) {
    switch (below(9)) {
      case 0: {  // bit flips
        const int flips = 1 + below(8);
        for (int i = 0; i < flips && !s.empty(); ++i) s[upTo(s.size() - 1)] ^= static_cast<char>(1 << below(8));
        return s;
      }
      case 1:  // truncation
        s.resize(upTo(s.size()));
        return s;
      case 2: {  // a byte range duplicated, rarely many times (past the 1 MB limit)
        const size_t a = upTo(s.size());
        const std::string range = s.substr(a, 1 + upTo(64));
        const size_t copies = below(50) == 0 ? 20000 : 1;
        std::string inserted;
        for (size_t i = 0; i < copies; ++i) inserted += range;
        s.insert(upTo(s.size()), inserted);
        return s;
      }
      case 3: {  // a byte range removed
        const size_t a = upTo(s.size());
        s.erase(a, 1 + upTo(64));
        return s;
      }
      case 4: {  // deep nesting around the limit of 64 containers, or far past it
        const size_t depth = pick(std::vector<size_t>{60, 62, 63, 64, 65, 100000});
        const std::string close = below(2) == 0 ? std::string(depth, ']') : "";
        return replaceValue(std::move(s), std::string(depth, '[') + "1" + close);
      }
      case 5:  // numbers at and past the limits of int, uint32, int64, uint64, double
        return replaceValue(std::move(s), pick(std::vector<std::string>{
                                              "1e999", "-1e999", "1e-400", "4294967356", "4294967295",
                                              "18446744073709551616", "18446744073709551615", "-1", "0", "-0",
                                              "2147483647", "2147483648", "-2147483649", "9223372036854775808",
                                              "-9223372036854775809", "1e308", "3.0", "29", "30", "1024",
                                              "4097"}));
      case 6: {  // long string values
        // Named, not a temporary: GCC 12 -O3 sees a false -Wrestrict in "\"" + std::string(...).
        const std::string value(pick(std::vector<size_t>{100, 10000, 300000}),
                                static_cast<char>('a' + below(26)));
        return replaceValue(std::move(s), "\"" + value + "\"");
      }
      case 7: {  // a long key (or one with an escaped newline) after a random '{'
        const size_t brace = s.find('{', upTo(s.size()));
        if (brace == std::string::npos) return s;
        const std::string key = below(4) == 0 ? "a\\nb" : std::string(10000, 'k');
        s.insert(brace + 1, "\"" + key + "\": 1,");
        return s;
      }
      default:  // other types
        return replaceValue(std::move(s), pick(std::vector<std::string>{
                                              "true", "null", "[]", "{}", "\"x\"", "[1, 2]", "{\"a\": 1}",
                                              "\"\\u0000\\n\"", "\"lsh\"", "\"dog\""}));
    }
  }

  // Replaces the scalar value after a random ':' by `value`; unchanged when
  // it finds none in a few tries.
  std::string replaceValue(std::string s, const std::string& value) {
    for (int attempt = 0; attempt < 8; ++attempt) {
      const size_t colon = s.find(':', upTo(s.size()));
      if (colon == std::string::npos) continue;
      size_t a = colon + 1;
      while (a < s.size() && (s[a] == ' ' || s[a] == '\n')) ++a;
      if (a >= s.size() || s[a] == '{' || s[a] == '[') continue;
      size_t b = a + 1;
      if (s[a] == '"') {
        while (b < s.size() && s[b] != '"') b += s[b] == '\\' ? 2 : 1;
        b = std::min(b + 1, s.size());
      } else {
        while (b < s.size() && std::string(",}] \n").find(s[b]) == std::string::npos) ++b;
      }
      return s.replace(a, b - a, value);
    }
    return s;
  }

  std::mt19937 rng_;
};

TEST(ConfigFuzz, EveryOutcomeIsADescriptorOrAShortOneLineError) {
  const std::vector<PresetText> presets = presetTexts();
  ASSERT_EQ(presets.size(), builtinPresets().size());
  Mutator mutator(kSeed);
  int created = 0, errors = 0;
  size_t longest = 0;
  for (const auto& preset : presets) {
    for (int i = 0; i < kIterationsPerPreset; ++i) {
      const std::string text = mutator.mutate(preset.text);
      const std::string where = preset.name + " #" + std::to_string(i) + ": " + abbreviate(text, 120);
      const auto path = ratvision::testing::writeFile("config_fuzz.json", text);
      try {
        const Preset p = loadConfigFile(path);
        const auto d = Descriptor::create(p.descriptor, p.options, p.where);
        ASSERT_NE(d, nullptr) << where;
        EXPECT_TRUE(d->options().is_object()) << where;
        d->checkImageSize(cv::Size(640, 480));
        ++created;
      } catch (const Error& e) {
        ++errors;
        const std::string m = e.what();
        EXPECT_EQ(m.find_first_of("\r\n"), std::string::npos) << where << "\n" << m;
        const std::string head = m.substr(0, m.find("; valid "));
        EXPECT_LE(head.size(), kMaxMessage) << where << "\n" << m;
        longest = std::max(longest, head.size());
      } catch (const std::exception& e) {
        ADD_FAILURE() << where << "\nnot a ratvision::Error: " << e.what();
      }
    }
  }
  // Both outcomes occur, so neither half of the check is vacuous.
  const int total = static_cast<int>(presets.size()) * kIterationsPerPreset;
  EXPECT_GT(created, total / 20);
  EXPECT_GT(errors, total / 2);
  std::printf("%d created, %d errors, longest message head %zu characters\n", created, errors, longest);
}

}  // namespace
}  // namespace ratvision::descriptors
