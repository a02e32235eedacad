// End-to-end tests of `ratvision report` on small bench and slam runs made
// here: one page with the table and every plot of the folders, --out as
// `table` has it, and bad input refused in one line with nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using namespace ratvision::testing;

// The PNG files of a folder and its subfolders, relative to it.
std::set<std::string> pngsOf(const fs::path& folder) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (e.path().extension() == ".png") out.insert(fs::relative(e.path(), folder).string());
  return out;
}

// The alt texts (the files) of the page's inline PNGs.
std::multiset<std::string> imagesOf(const std::string& html) {
  std::multiset<std::string> out;
  const std::string img = "<img src=\"data:image/png;base64,";
  for (size_t at = html.find(img); at != std::string::npos; at = html.find(img, at + 1)) {
    const size_t alt = html.find("alt=\"", at) + 5;
    out.insert(html.substr(alt, html.find('"', alt) - alt));
  }
  return out;
}

TEST(ReportCli, BenchAndSlamFoldersMakeOnePageWithTheTableAndEveryPlot) {
  const fs::path bench = smallRun("bench"), slam = smallRun("slam");
  const fs::path file = fresh("report.html");
  const Result r = run("report " + bench.string() + " " + slam.string() + " --out " + file.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "wrote " + file.string() + "\n");
  const std::string html = slurp(file);
  // The comparison table of both folders' runs, as `table` has it.
  EXPECT_TRUE(has(html, "<h2>Comparison</h2>\n<table>\n<thead><tr><th>descriptor</th><th>backend</th>"));
  EXPECT_TRUE(has(html, "<tr><td>intensity</td><td>–</td>"));
  EXPECT_TRUE(has(html, "<tr><td></td><td>cuf</td>"));  // the descriptor of the row above left blank
  // Every PNG of each folder once: bench's at the top and in its run folder, slam's map and pose cells.
  std::multiset<std::string> expected;
  for (const auto& p : pngsOf(bench)) expected.insert(p);
  for (const auto& p : pngsOf(slam)) expected.insert(p);
  EXPECT_EQ(expected.size(), 8u);
  EXPECT_TRUE(expected.count("pr.png") && expected.count("recall_at_n.png") && expected.count("intensity/distance.png") &&
              expected.count("intensity-cuf/map.png"));
  EXPECT_EQ(imagesOf(html), expected);
  EXPECT_FALSE(has(html, "http://"));
  EXPECT_FALSE(has(html, "https://"));
  EXPECT_FALSE(has(html, "<script"));

  // --quiet: nothing said; the same page again.
  const fs::path quiet = fresh("quiet.html");
  const Result q = run("report --quiet --out " + quiet.string() + " " + bench.string() + " " + slam.string());
  ASSERT_EQ(q.status, 0) << q.err;
  EXPECT_EQ(q.err, "");
  EXPECT_EQ(slurp(quiet), html);
}

TEST(ReportCli, ATuneFolderHasItsSweepAndRankingAndNoRowInTheTable) {
  const fs::path bench = smallRun("bench");
  const fs::path tune = fresh("report_tune");
  const fs::path space = config("space.json", R"({"vt_match_threshold": [0.05, 0.1]})");
  const fs::path world = config("world0.json", "{\"width\": 160, \"height\": 120}");
  const Result t = run("tune --quiet --synth-config " + world.string() + " --space " + space.string() +
                       " --out " + tune.string());
  ASSERT_EQ(t.status, 0) << t.err;
  const fs::path file = fresh("tune_report.html");
  const Result r = run("report --quiet --out " + file.string() + " " + tune.string() + " " + bench.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(file);
  EXPECT_TRUE(has(html, "<p><code>ratvision tune</code>, 2 trials</p>"));
  EXPECT_TRUE(has(html, "<tr><td>space: vt_match_threshold</td><td>[0.05,0.1]</td></tr>"));
  EXPECT_TRUE(has(html, "<tr><th>rank</th><th>trial</th><th>vt_match_threshold</th><th>auc</th>"));
  // The ranking's rows as ranking.csv has them.
  const std::vector<std::vector<std::string>> ranking = csvRows(tune / "ranking.csv");
  ASSERT_EQ(ranking.size(), 2u);
  EXPECT_TRUE(has(html, "<tr><td>1</td><td>" + ranking[0][1] + "</td><td>" + ranking[0][2] + "</td>"));
  // The comparison table has the one bench run only.
  const size_t table = html.find("<h2>Comparison</h2>"), end = html.find("</table>", table);
  const std::string rows = html.substr(table, end - table);
  EXPECT_EQ(lines(rows), 6u) << rows;  // heading, <table>, header, <tbody>, one row, </tbody>
  EXPECT_TRUE(has(rows, "<tr><td>intensity</td>"));
}

TEST(ReportCli, OutIsKeptWithoutForceAndAFolderIsRefused) {
  const fs::path bench = smallRun("bench");
  const fs::path file = fresh("kept.html");
  std::ofstream(file) << "mine";
  Result r = run("report --out " + file.string() + " " + bench.string());
  EXPECT_EQ(r.status, 5);
  EXPECT_EQ(r.err, "ratvision: error: " + file.string() + ": exists; --force replaces a file RatVision wrote\n");
  EXPECT_EQ(slurp(file), "mine");
  r = run("report --force --quiet --out " + file.string() + " " + bench.string());
  EXPECT_EQ(r.status, 5);
  EXPECT_TRUE(has(r.err, "was not written by RatVision")) << r.err;
  EXPECT_EQ(slurp(file), "mine");
  fs::remove(file);
  ASSERT_EQ(run("report --quiet --out " + file.string() + " " + bench.string()).status, 0);
  r = run("report --force --quiet --out " + file.string() + " " + bench.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(slurp(file), "<!DOCTYPE html>"));
  const fs::path folder = fresh("a_folder");
  fs::create_directories(folder);
  r = run("report --out " + folder.string() + " " + bench.string());
  EXPECT_EQ(r.status, 5);
  EXPECT_TRUE(has(r.err, folder.string() + ": is a folder"));
  r = run("report " + bench.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--out is required"));
}

TEST(ReportCli, BadInputIsOneLineNamingTheFolderAndLeavesNothing) {
  const fs::path bench = smallRun("bench");
  const fs::path synth = fresh("report_synth");
  ASSERT_EQ(run("synth --quiet --out " + synth.string() + " --config " + config("world0.json", "").string()).status,
            0);
  const auto [cut, unfinished] = brokenCopies(bench, "report_");
  struct Case {
    std::string args;
    int status;
    std::string names;
  };
  const Case cases[] = {
      {plainFolder().string(), 4, plainFolder().string() + ": not a RatVision run folder"},
      {(tmpRoot() / "absent").string(), 4, "absent: no such folder"},
      {synth.string(), 4, synth.string() + ": written by `ratvision synth`"},
      {cut.string(), 4, (cut / "results.json").string() + ": invalid JSON"},
      {unfinished.string(), 4, unfinished.string() + ": no results.json"},
  };
  for (const Case& c : cases) {
    const fs::path out = fresh("bad_report.html");
    const Result r = run("report " + bench.string() + " " + c.args + " --out " + out.string());
    EXPECT_EQ(r.status, c.status) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(has(r.err, c.names)) << c.args;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_EQ(leftovers(tmpRoot()), "") << c.args;
  }
  const fs::path out = fresh("no_runs.html");
  const Result none = run("report --out " + out.string());
  EXPECT_EQ(none.status, 2);
  EXPECT_EQ(lines(none.err), 1u) << none.err;
  EXPECT_TRUE(has(none.err, "runs is required"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
