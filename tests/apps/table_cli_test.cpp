// End-to-end tests of `ratvision table` on small bench and slam runs made
// here: the numbers of results.json rounded in the table, the formats, the
// paper style, --out written whole or not at all, and every refusal.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/apps/cli_support.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace ratvision::testing;

Json results(const fs::path& folder) { return Json::parse(slurp(folder / "results.json")); }

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

TEST(TableCli, BenchAndSlamFoldersMakeOneMarkdownTableOfTheirRoundedNumbers) {
  const fs::path bench = smallRun("bench"), slam = smallRun("slam");
  const Result r = run("table " + bench.string() + " " + slam.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // A header, the rule, one row per run (the descriptor is named after its config file).
  ASSERT_EQ(lines(r.out), 4u) << r.out;
  EXPECT_TRUE(has(r.out, "| descriptor | backend |   AUC | R@100P |"));
  EXPECT_TRUE(has(r.out, "| map TP | map FP | map P | map R | ATE m |\n"));
  const Json b = results(bench)["runs"][0], s = results(slam)["runs"][0];
  const std::string bench_row = r.out.substr(r.out.find("| intensity "));
  EXPECT_TRUE(has(bench_row, fixed(b["retrieval"]["auc"].get<double>(), 3)));
  EXPECT_TRUE(has(bench_row, " " + std::to_string(b["learning"]["tp"].get<int>()) + " |"));
  // The bench run has no map and the slam run no retrieval: missing, not 0.
  EXPECT_TRUE(has(bench_row, "| –       |"));
  const std::string slam_row = r.out.substr(r.out.rfind("\n|  ", r.out.size() - 2) + 1);
  EXPECT_TRUE(has(slam_row, "| cuf     |     – |      – |"));
  EXPECT_TRUE(has(slam_row, fixed(s["map"]["ate_rmse_m"].get<double>(), 3) + " |\n"));

  // --digits and a chosen metric.
  const Result d = run("table " + bench.string() + " --metrics retrieval.auc --digits 5 --format csv");
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(d.out, "descriptor,AUC\nintensity," + fixed(b["retrieval"]["auc"].get<double>(), 5) + "\n");
}

TEST(TableCli, PaperStyleReproducesTheLayoutOfTheFtRatSlamTable) {
  const fs::path bench = smallRun("bench");
  const Json l = results(bench)["runs"][0]["learning"];
  const Result r = run("table --style paper --format csv " + bench.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "Dataset,Method,Expected loop closures,TP,FP,FN,Precision,Recall\nsynthetic 160x120,intensity," +
                       std::to_string(l["expected"].get<int>()) + "," + std::to_string(l["tp"].get<int>()) + "," +
                       std::to_string(l["fp"].get<int>()) + "," + std::to_string(l["fn"].get<int>()) + "," +
                       fixed(100 * l["precision"].get<double>(), 1) + "," + fixed(100 * l["recall"].get<double>(), 1) +
                       "\n");
  const Result latex = run("table --style paper --format latex " + bench.string());
  ASSERT_EQ(latex.status, 0) << latex.err;
  EXPECT_TRUE(has(latex.out, "\\begin{tabular}{llrrrrrr}\n\\toprule\n"));
  EXPECT_TRUE(has(latex.out, fixed(100 * l["precision"].get<double>(), 1) + "\\%"));
}

TEST(TableCli, OutWritesTheWholeTableOrNothing) {
  const fs::path bench = smallRun("bench");
  const Result shown = run("table --format json " + bench.string());
  ASSERT_EQ(shown.status, 0) << shown.err;
  EXPECT_EQ(Json::parse(shown.out)["columns"][0], "descriptor");
  const fs::path file = fresh("table.json");
  Result r = run("table --quiet --format json --out " + file.string() + " " + bench.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(slurp(file), shown.out);

  // An existing file is kept without --force and replaced with it.
  std::ofstream(file) << "mine";
  r = run("table --out " + file.string() + " " + bench.string());
  EXPECT_EQ(r.status, 5);
  EXPECT_TRUE(has(r.err, file.string() + ": exists; --force replaces it"));
  EXPECT_EQ(slurp(file), "mine");
  r = run("table --force --out " + file.string() + " " + bench.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "wrote " + file.string() + "\n");
  EXPECT_TRUE(has(slurp(file), "| descriptor |"));

  // A refused input writes nothing at all.
  const fs::path none = fresh("none.md");
  r = run("table --out " + none.string() + " " + bench.string() + " " + tmpRoot().string());
  EXPECT_EQ(r.status, 4);
  EXPECT_FALSE(fs::exists(none));
  EXPECT_FALSE(fs::exists(fs::path(none.string() + ".tmp")));
}

TEST(TableCli, BadInputIsOneLineNamingTheCulpritAndWritesNothing) {
  const fs::path bench = smallRun("bench"), slam = smallRun("slam");
  const fs::path other_world = smallRun("bench", "128, \"height\": 96");
  const fs::path synth = fresh("synth_folder");
  ASSERT_EQ(run("synth --quiet --out " + synth.string() + " --config " + config("world0.json", "").string()).status, 0);
  // A run folder whose results.json was cut short, and one without it.
  const auto [cut, unfinished] = brokenCopies(bench, "");
  struct Case {
    std::string args;
    int status;
    std::string names;
  };
  const Case cases[] = {
      {tmpRoot().string(), 4, tmpRoot().string() + ": not a RatVision run folder"},
      {(bench / "results.json").string(), 4, "results.json: not a folder"},
      {(tmpRoot() / "absent").string(), 4, "absent: no such folder"},
      {synth.string(), 4, synth.string() + ": written by `ratvision synth`"},
      {cut.string(), 4, (cut / "results.json").string() + ": invalid JSON"},
      {unfinished.string(), 4, unfinished.string() + ": no results.json"},
      {bench.string() + " " + other_world.string() + " --rows descriptor", 4,
       other_world.string() + ": dataset 'synthetic 128x96' differs from 'synthetic 160x120' of " + bench.string()},
      {"--style paper " + bench.string() + " " + slam.string(), 4, slam.string() + ": a slam run folder"},
      {bench.string() + " " + bench.string(), 3, "two runs give the same row"},
      {bench.string() + " --metrics learning.tpp", 3, "metric 'learning.tpp' is in none of the runs"},
      {bench.string() + " --rows descriptr", 3, "key 'descriptr' is in none of the runs"},
      {bench.string() + " --style paper --rows descriptor", 3, "--style paper fixes the rows"},
      {bench.string() + " --format html", 2, "--format"},
      {bench.string() + " --digits -1", 2, "--digits"},
      {"", 2, "is required"},
  };
  for (const Case& c : cases) {
    const fs::path out = fresh("bad_table.md");
    const Result r = run("table " + c.args + " --out " + out.string());
    EXPECT_EQ(r.status, c.status) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_TRUE(has(r.err, c.names)) << c.args;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // Two datasets are fine where the table names them.
  const Result both = run("table --format csv --metrics learning.tp " + bench.string() + " " + other_world.string());
  ASSERT_EQ(both.status, 0) << both.err;
  EXPECT_TRUE(has(both.out, "dataset,descriptor,TP\nsynthetic 160x120,intensity,"));
  EXPECT_TRUE(has(both.out, "\nsynthetic 128x96,intensity,"));
}

}  // namespace
