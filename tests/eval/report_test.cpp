// The HTML report on folders written here: base64 against RFC 4648's
// vectors and a plain decoder, the HTML table's escaping and marks, every
// PNG of a folder inline once and in the documented order, tune folders,
// nothing that links out, and the refusals.
#include "eval/report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/error.h"
#include "eval/plots.h"
#include "eval/table.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {

namespace fs = std::filesystem;
using ratvision::testing::has;
using ratvision::testing::slurp;
using ratvision::testing::writeFile;

// A plain base64 decoder (RFC 4648, padded), written apart from the encoder.
std::string decodeBase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    const size_t v = alphabet.find(c);
    if (v == std::string::npos) ADD_FAILURE() << "not base64: " << c;
    bits = (bits << 6) | static_cast<unsigned>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out += static_cast<char>((bits >> count) & 0xFF);
    }
  }
  return out;
}

TEST(Base64, Rfc4648VectorsAndBytesWithTheHighBit) {
  EXPECT_EQ(base64Encode(""), "");
  EXPECT_EQ(base64Encode("f"), "Zg==");
  EXPECT_EQ(base64Encode("fo"), "Zm8=");
  EXPECT_EQ(base64Encode("foo"), "Zm9v");
  EXPECT_EQ(base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64Encode("foobar"), "Zm9vYmFy");
  // 0xFF 0xFE 0x00 = 111111 111111 111000 000000; a zero byte is data, not an end.
  EXPECT_EQ(base64Encode(std::string("\xFF\xFE\x00", 3)), "//4A");
  EXPECT_EQ(base64Encode(std::string("\x00", 1)), "AA==");
  // 0xFB 0xEF = 111110 111110 1111(00): '+', '+', '8' and one '='.
  EXPECT_EQ(base64Encode("\xFB\xEF"), "++8=");
}

TEST(Base64, DecodesBackToEveryByteAtEveryLength) {
  std::mt19937 rng(7);
  for (size_t n = 0; n < 70; ++n) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
    const std::string text = base64Encode(bytes);
    EXPECT_EQ(text.size(), (n + 2) / 3 * 4) << n;
    EXPECT_EQ(decodeBase64(text), bytes) << n;
  }
}

TEST(Report, HtmlTableEscapesTextAndMarksTheBest) {
  EXPECT_EQ(htmlEscape("a<b>&\"c\"'"), "a&lt;b&gt;&amp;&quot;c&quot;'");
  Table t;
  t.columns = {{"descriptor & <label>", false, false, false, Better::kNone},
               {"TP", true, true, false, Better::kHigher},
               {"P", true, false, true, Better::kHigher}};
  t.key_columns = 1;
  t.rows = {{{true, "<b>\"x\"", 0.0, false}, {true, "3", 3.0, true}, {true, "50.0", 50.0, false}},
            {{true, "y&z", 0.0, false}, {true, "1", 1.0, false}, {false, "", 0.0, false}}};
  EXPECT_EQ(formatHtml(t),
            "<table>\n<thead><tr><th>descriptor &amp; &lt;label&gt;</th><th class=\"num\">TP</th>"
            "<th class=\"num\">P</th></tr></thead>\n<tbody>\n"
            "<tr><td>&lt;b&gt;&quot;x&quot;</td><td class=\"num\"><strong>3</strong></td>"
            "<td class=\"num\">50.0%</td></tr>\n"
            "<tr><td>y&amp;z</td><td class=\"num\">1</td><td class=\"num\">–</td></tr>\n"
            "</tbody>\n</table>\n");
}

const std::string kBenchMarker = R"({"id":"1","command":"bench"})";
const std::string kBenchResults =
    R"({"dataset": {"posing": "one_sequence", "source": "synthetic", "synthetic": {"width": 64, "height": 48}},
        "config": {"min_gap": 5},
        "runs": [{"label": "b<run>", "descriptor": "orb", "preset": null, "folder": "second",
                  "learning": {"tp": 2}},
                 {"label": "a", "descriptor": "intensity_profile", "preset": null, "folder": "first",
                  "learning": {"tp": 5}},
                 {"label": "c", "descriptor": "gabor_grid", "preset": null, "folder": null,
                  "skipped": "frames too small"}]})";

// A PNG of one colour, w x h.
void png(const fs::path& path, int w, int h, int shade) {
  fs::create_directories(path.parent_path());
  writePng(cv::Mat3b(h, w, cv::Vec3b(static_cast<uchar>(shade), 40, 200)), path);
}

// A bench folder: the top plots, two run folders given in results.json's
// order second, first, one more folder and PNG that no run names.
fs::path benchFolder(const std::string& name) {
  const fs::path dir = ratvision::testing::freshDir(name);
  writeFile(name + "/.ratvision-run", kBenchMarker);
  writeFile(name + "/results.json", kBenchResults);
  int shade = 0;  // every file different
  for (const char* p : {"distance.png", "templates.png", "pr.png", "extra.png", "first/distance.png",
                        "first/templates.png", "second/templates.png", "zz/a.png"}) {
    shade += 20;
    png(dir / p, 30 + shade, 20, shade);
  }
  writeFile(name + "/first/pr.csv", "threshold,precision,recall\n");
  return dir;
}

struct Image {
  std::string alt;    // the file, relative to its folder
  std::string bytes;  // the decoded data
};

// Every <img> of the page: its alt text and decoded data.
std::vector<Image> images(const std::string& html) {
  std::vector<Image> out;
  const std::string open = "<img src=\"data:image/png;base64,";
  for (size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) {
    EXPECT_EQ(html.compare(at, open.size(), open), 0) << html.substr(at, 60);
    const size_t data = at + open.size(), end = html.find('"', data);
    const size_t alt = html.find("alt=\"", end) + 5;
    out.push_back({html.substr(alt, html.find('"', alt) - alt), decodeBase64(html.substr(data, end - data))});
  }
  return out;
}

// Nothing the page would fetch: every src and href is inline data or an anchor.
void expectSelfContained(const std::string& html) {
  EXPECT_FALSE(has(html, "http://"));
  EXPECT_FALSE(has(html, "https://"));
  EXPECT_FALSE(has(html, "<script"));
  EXPECT_FALSE(has(html, "<link"));
  for (const std::string attr : {"src=\"", "href=\""})
    for (size_t at = html.find(attr); at != std::string::npos; at = html.find(attr, at + 1)) {
      const std::string value = html.substr(at + attr.size(), 12);
      EXPECT_TRUE(value.rfind("data:image/", 0) == 0 || value[0] == '#') << value;
    }
}

TEST(Report, BenchFolderHasEveryPngInlineOnceInTheDocumentedOrder) {
  const fs::path dir = benchFolder("bench_run");
  const std::vector<fs::path> expected = {"pr.png",           "templates.png",       "distance.png",
                                          "extra.png",        "second/templates.png", "first/templates.png",
                                          "first/distance.png", "zz/a.png"};
  EXPECT_EQ(reportImages(dir, {"second", "first"}), expected);
  const std::string html = buildReport({dir.string()});
  const std::vector<Image> shown = images(html);
  ASSERT_EQ(shown.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(shown[i].alt, expected[i].string());
    EXPECT_EQ(shown[i].bytes, slurp(dir / expected[i])) << expected[i];
    EXPECT_TRUE(has(html, "<figcaption><code>" + expected[i].string() + "</code>"));
  }
  EXPECT_TRUE(has(html, "<code>pr.png</code>: precision-recall curves"));
  expectSelfContained(html);
  // The comparison table: both runs that ran, the skipped one missing, the label escaped.
  EXPECT_TRUE(has(html, "<tr><td>b&lt;run&gt;</td>"));
  EXPECT_TRUE(has(html, "<td class=\"num\"><strong>5</strong></td>"));
  EXPECT_TRUE(has(html, "<li>c: frames too small</li>"));
  EXPECT_TRUE(html.rfind("<!DOCTYPE html>\n", 0) == 0);
  EXPECT_TRUE(has(html, "<style>\n"));
  EXPECT_TRUE(has(html, "</body>\n</html>\n"));
}

fs::path tuneFolder(const std::string& name, size_t trials) {
  const fs::path dir = ratvision::testing::freshDir(name);
  writeFile(name + "/.ratvision-run", R"({"id":"9","command":"tune"})");
  // A grid of one value per trial (0.05, 0.1, 2.0, 3.0, ...), each trial its grid point.
  const auto value = [](size_t t) { return t == 0 ? Json(0.05) : t == 1 ? Json(0.1) : Json(static_cast<double>(t)); };
  Json values = Json::array();
  for (size_t t = 0; t < std::max<size_t>(trials, 2); ++t) values.push_back(value(t));
  std::string log = Json{{"sweep", {{"descriptor", "intensity_profile"}, {"metric", "auc"}, {"mode", "retrieval"},
                                    {"strategy", "grid"}, {"space", {{"vt_match_threshold", values}}},
                                    {"base_options", {{"vt_match_threshold", 0.1}}}, {"dataset", {{"a", 1}}}}}}
                        .dump() +
                    "\n";
  std::string csv = "rank,trial,vt_match_threshold,auc\n";
  for (size_t t = 0; t < trials; ++t) {
    log += Json{{"trial", t}, {"params", {{"vt_match_threshold", value(t)}}}, {"metrics", Json::object()}, {"seconds", 1}}.dump() + "\n";
    csv += std::to_string(t + 1) + "," + std::to_string(t) + ",0.05,0." + std::to_string(900 - t) + "\n";
  }
  writeFile(name + "/trials.jsonl", log);
  writeFile(name + "/ranking.csv", csv);
  return dir;
}

TEST(Report, TuneFolderShowsItsSweepRankingAndPlotButNoTableRow) {
  const fs::path tune = tuneFolder("tune_run", 2);
  png(tune / "tune.png", 40, 30, 90);
  const std::string html = buildReport({tune.string()});
  EXPECT_TRUE(has(html, "<tr><td>metric</td><td>auc</td></tr>"));
  EXPECT_TRUE(has(html, "<tr><td>space: vt_match_threshold</td><td>[0.05,0.1]</td></tr>"));
  EXPECT_TRUE(has(html, "<tr><th>rank</th><th>trial</th><th>vt_match_threshold</th><th>auc</th></tr>\n"
                        "<tr><td>1</td><td>0</td><td>0.05</td><td>0.900</td></tr>\n"));
  EXPECT_TRUE(has(html, "No bench or slam runs"));
  const std::vector<Image> shown = images(html);
  ASSERT_EQ(shown.size(), 1u);
  EXPECT_EQ(shown[0].alt, "tune.png");
  EXPECT_EQ(shown[0].bytes, slurp(tune / "tune.png"));
  expectSelfContained(html);

  // Beside a bench folder, the table has the bench runs only; a long ranking is cut.
  const fs::path big = tuneFolder("big_tune", 60);
  const std::string both = buildReport({benchFolder("bench_beside").string(), big.string()});
  EXPECT_TRUE(has(both, "<tr><td>a</td>"));
  EXPECT_FALSE(has(both, "No bench or slam runs"));
  EXPECT_TRUE(has(both, "<tr><td>50</td><td>49</td>"));
  EXPECT_FALSE(has(both, "<tr><td>51</td>"));
  EXPECT_TRUE(has(both, "The first 50 of 60 trials"));
}

TEST(Report, RefusesWhatIsNotACompleteRunFolderNamingIt) {
  const fs::path unfinished = ratvision::testing::freshDir("unfinished");
  writeFile("unfinished/.ratvision-run", kBenchMarker);
  const fs::path no_ranking = tuneFolder("no_ranking", 1);
  fs::remove(no_ranking / "ranking.csv");
  const fs::path bad_png = benchFolder("bad_png");
  writeFile("bad_png/first/templates.png", "GIF89a");
  struct Case {
    fs::path folder;
    std::string message;
  };
  const Case cases[] = {
      {ratvision::testing::freshDir("plain_folder"), "plain_folder: not a RatVision run folder"},
      {unfinished, "unfinished: no results.json"},
      {no_ranking, "no_ranking: no ranking.csv"},
      {bad_png, (bad_png / "first/templates.png").string() + ": not a PNG file"},
  };
  for (const Case& c : cases) {
    try {
      buildReport({benchFolder("good_first").string(), c.folder.string()});
      ADD_FAILURE() << "no error for " << c.folder;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_TRUE(has(e.what(), c.message));
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ratvision::eval
