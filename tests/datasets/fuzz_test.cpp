// Mutated ground-truth files and images: every outcome must be success or a
// ratvision::Error with a one-line message of bounded length; never another
// exception type, never a crash (run it under -DRATVISION_SANITIZE=ON too).

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "datasets/ground_truth.h"
#include "datasets/image_file.h"
#include "tests/support/temp_dir.h"

namespace ratvision::datasets {
namespace {
namespace fs = std::filesystem;

constexpr size_t kMaxMessage = 300;

const char* const kHugeNumbers[] = {"1e308", "-1e308", "1e400", "99999999999999999999999", "18446744073709551616",
                                    "4294967297", "-0", "nan", "inf", "0x10", "1e-400", "+7", "3.5"};

// Start positions of the fields of a CSV text.
std::vector<size_t> fieldStarts(const std::string& s) {
  std::vector<size_t> starts = {0};
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == ',' || s[i] == '\n') starts.push_back(i + 1);
  }
  return starts;
}

// One to three random edits: bit flips, truncation, duplicated and removed
// byte ranges, random bytes, and for CSV huge or odd numbers put in a field.
std::string mutate(std::string s, std::mt19937& rng, bool csv) {
  auto below = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>(rng() % n); };
  const size_t edits = 1 + below(3);
  for (size_t k = 0; k < edits; ++k) {
    switch (below(csv ? 7 : 5)) {
      case 0:
        if (!s.empty()) s[below(s.size())] ^= static_cast<char>(1 << below(8));
        break;
      case 1:
        s.resize(below(s.size() + 1));
        break;
      case 2: {
        const std::string range = s.substr(below(s.size() + 1), 1 + below(64));
        s.insert(below(s.size() + 1), range);
        break;
      }
      case 3:
        s.erase(below(s.size() + 1), 1 + below(64));
        break;
      case 4:
        if (!s.empty()) s[below(s.size())] = static_cast<char>(rng());
        break;
      case 5: {  // a huge number at the start of a field
        const std::vector<size_t> starts = fieldStarts(s);
        s.insert(starts[below(starts.size())], kHugeNumbers[below(std::size(kHugeNumbers))]);
        break;
      }
      default: {  // a field replaced by a very long number
        const std::vector<size_t> starts = fieldStarts(s);
        const size_t at = starts[below(starts.size())];
        const size_t end = std::min(s.find_first_of(",\n", at), s.size());
        s.replace(at, end - at, std::string(20 + below(2000), static_cast<char>('1' + below(9))));
        break;
      }
    }
  }
  return s;
}

struct Tally {
  size_t ok = 0, errors = 0;
};

// Runs f on input number i; records the outcome and fails the test on
// anything but success or a clean one-line ratvision::Error.
void expectClean(const std::function<void()>& f, const std::string& what, size_t i, Tally& tally) {
  try {
    f();
    ++tally.ok;
  } catch (const Error& e) {
    ++tally.errors;
    const std::string m = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << what << " #" << i << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << what << " #" << i << ": " << m;
    EXPECT_LE(m.size(), kMaxMessage) << what << " #" << i << ": " << m.substr(0, 1000);
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << " #" << i << ": " << typeid(e).name() << ": " << e.what();
  } catch (...) {
    ADD_FAILURE() << what << " #" << i << ": an exception of unknown type";
  }
}

fs::path writeInput(const std::string& name, const std::string& bytes) {
  return ratvision::testing::writeFile("fuzz_" + name, bytes);
}

TEST(Fuzz, MatchAndRevisitListsFailCleanly) {
  const std::string valid = "query,ref,hard\n5,1,1\n6,2,0\n\n9,3,1\n7,0,0\n";
  std::mt19937 rng(20240601);
  Tally match, revisit;
  for (size_t i = 0; i < 2000; ++i) {
    const fs::path p = writeInput("matches.csv", mutate(valid, rng, true));
    expectClean([&] { loadMatchList(p, 10, 10); }, "loadMatchList", i, match);
    size_t ignored = 0;
    expectClean([&] { loadRevisitList(p, 10, 2, &ignored); }, "loadRevisitList", i, revisit);
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_GT(match.ok, 50u);  // the mutations leave some files valid and break others
  EXPECT_GT(match.errors, 50u);
  EXPECT_GT(revisit.ok, 50u);
  EXPECT_GT(revisit.errors, 50u);
}

TEST(Fuzz, PositionsFailCleanly) {
  const std::string valid = "frame,x,y,theta\n0,0,0,0\n1,1.5,0,0.1\n2,3,0.5,-0.2\n3,1.4,0.1,3.1\n4,0,0,1e-3\n";
  std::mt19937 rng(7);
  Tally tally;
  for (size_t i = 0; i < 2000; ++i) {
    const fs::path p = writeInput("poses.csv", mutate(valid, rng, true));
    bool has_theta = false;
    expectClean([&] { loadPositions(p, 5, &has_theta); }, "loadPositions", i, tally);
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_GT(tally.ok, 50u);
  EXPECT_GT(tally.errors, 50u);
}

TEST(Fuzz, ImagesFailCleanly) {
  cv::Mat bgr(12, 16, CV_8UC3), grey(12, 16, CV_8UC1);
  cv::randu(bgr, 0, 256);
  cv::randu(grey, 0, 256);
  std::mt19937 rng(99);
  for (const std::string ext : {".png", ".jpg", ".bmp", ".pgm"}) {
    const fs::path original = ratvision::testing::tmpRoot() / ("fuzz_original" + ext);
    ASSERT_TRUE(cv::imwrite(original.string(), ext == ".pgm" ? grey : bgr));
    const std::string valid = ratvision::testing::slurp(original);
    Tally tally;
    for (size_t i = 0; i < 1000; ++i) {
      const fs::path p = writeInput("image" + ext, mutate(valid, rng, false));
      // Mostly a small limit, so that a header grown by a bit flip is refused
      // before decoding instead of allocating; sometimes the default.
      const size_t max_pixels = i % 4 == 0 ? kDefaultMaxPixels : 4096;
      expectClean(
          [&] {
            const cv::Mat image = readImage(p, max_pixels);
            EXPECT_TRUE(image.type() == CV_8UC1 || image.type() == CV_8UC3) << ext << " #" << i;
            EXPECT_LE(image.total(), max_pixels) << ext << " #" << i;
          },
          "readImage " + ext, i, tally);
      if (::testing::Test::HasFailure()) return;
    }
    // Some mutations must leave a decodable file, except for PNG, where a CRC
    // guards every byte; and many must break it.
    if (ext != ".png") {
      EXPECT_GT(tally.ok, 10u) << ext;
    }
    EXPECT_GT(tally.errors, 100u) << ext;
  }
}

}  // namespace
}  // namespace ratvision::datasets
