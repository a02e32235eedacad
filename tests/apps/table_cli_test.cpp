// End-to-end tests of `ratvision table` on small bench, slam and tune runs
// made here: the numbers of results.json and trials.jsonl rounded in the
// table, the formats, the paper style, --out written whole or not at all,
// and every refusal.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/apps/cli_support.h"
#include "tests/support/shared_data.h"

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
  EXPECT_TRUE(has(r.out, "| descriptor | backend | queries |   AUC | R@100P |"));
  EXPECT_TRUE(has(r.out, "| map TP | map FP | map P | map R | ATE m |\n"));
  const Json b = results(bench)["runs"][0], s = results(slam)["runs"][0];
  const std::string bench_row = r.out.substr(r.out.find("| intensity "));
  EXPECT_TRUE(has(bench_row, fixed(b["retrieval"]["auc"].get<double>(), 3)));
  EXPECT_TRUE(has(bench_row, " " + std::to_string(b["learning"]["tp"].get<int>()) + " |"));
  // The bench run has no map and the slam run no retrieval: missing, not 0.
  EXPECT_TRUE(has(bench_row, "| –       |"));
  const std::string slam_row = r.out.substr(r.out.rfind("\n|  ", r.out.size() - 2) + 1);
  EXPECT_TRUE(has(slam_row, "| cuf     |       – |     – |      – |"));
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

  // Our file is kept without --force and replaced with it.
  r = run("table --out " + file.string() + " " + bench.string());
  EXPECT_EQ(r.status, 5);
  EXPECT_TRUE(has(r.err, file.string() + ": exists; --force replaces a file RatVision wrote"));
  EXPECT_EQ(slurp(file), shown.out);
  r = run("table --force --out " + file.string() + " " + bench.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "wrote " + file.string() + "\n");
  EXPECT_TRUE(has(slurp(file), "| descriptor |"));
  // A user's file, or ours once edited, is never replaced, not even with --force.
  std::ofstream(file, std::ios::app) << "my note\n";
  r = run("table --force --out " + file.string() + " " + bench.string());
  EXPECT_EQ(r.status, 5);
  EXPECT_TRUE(has(r.err, file.string() + ": was not written by RatVision, or was changed since")) << r.err;
  EXPECT_TRUE(has(slurp(file), "my note"));

  // A refused input writes nothing at all.
  const fs::path none = fresh("none.md");
  r = run("table --out " + none.string() + " " + bench.string() + " " + plainFolder().string());
  EXPECT_EQ(r.status, 4);
  EXPECT_FALSE(fs::exists(none));
  EXPECT_EQ(leftovers(tmpRoot()), "");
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
      {plainFolder().string(), 4, plainFolder().string() + ": not a RatVision run folder"},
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

TEST(TableCli, ANulInALabelIsWrittenWholeToStdoutAsToAFile) {
  const fs::path copy = fresh("nul_label");
  fs::copy(smallRun("bench"), copy, fs::copy_options::recursive);
  std::string results = slurp(copy / "results.json");
  const std::string label = "\"label\": \"intensity\"";
  ASSERT_NE(results.find(label), std::string::npos);
  results.replace(results.find(label), label.size(), "\"label\": \"inten\\u0000sity\"");
  std::ofstream(copy / "results.json", std::ios::trunc) << results;
  const Result shown = run("table " + copy.string());
  ASSERT_EQ(shown.status, 0) << shown.err;
  EXPECT_TRUE(has(shown.out, std::string("inten\0sity", 10)));
  const fs::path file = fresh("nul_table.md");
  ASSERT_EQ(run("table --quiet --out " + file.string() + " " + copy.string()).status, 0);
  EXPECT_EQ(shown.out, slurp(file));
  EXPECT_EQ(shown.out.back(), '\n');
}

TEST(TableCli, AFifoAsResultsJsonIsRefusedAtOnce) {
  const fs::path copy = fresh("fifo_results");
  fs::copy(smallRun("bench"), copy, fs::copy_options::recursive);
  fs::remove(copy / "results.json");
  ASSERT_EQ(::mkfifo((copy / "results.json").c_str(), 0600), 0);
  for (const std::string& command : {std::string("table"), "report --out " + fresh("fifo.html").string()}) {
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = run(command + " " + copy.string());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
    EXPECT_EQ(r.status, 4) << r.err;
    EXPECT_TRUE(has(r.err, (copy / "results.json").string() + ": is not a regular file")) << r.err;
  }
}

// A tune folder (made once): the intensity profile's threshold at two values
// on the default synthetic world.
const fs::path& smallTune() {
  static const fs::path made = [] {
    const fs::path space = config("tiny_space.json", R"({"vt_match_threshold": [0.02, 0.05]})");
    const fs::path out = fresh("tune_run");
    const Result r = run("tune --quiet --space " + space.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return out;
  }();
  return made;
}

// The lines of a tune folder's log, in file order: the sweep, then the trials.
std::vector<Json> logLines(const fs::path& folder) {
  std::vector<Json> out;
  std::ifstream in(folder / "trials.jsonl");
  for (std::string line; std::getline(in, line);) out.push_back(Json::parse(line));
  return out;
}

TEST(TableCli, TuneFolderGivesOneRowPerTrialWithTheNumbersOfItsLog) {
  const fs::path tune = smallTune();
  std::vector<Json> trials = logLines(tune);
  const Json sweep = trials.at(0)["sweep"];
  trials.erase(trials.begin());
  ASSERT_EQ(trials.size(), 2u);
  // The default: trial and the searched option, the retrieval metrics of the sweep's mode.
  const Result r = run("table --format csv " + tune.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::string expected = "trial,options.vt_match_threshold,AUC,R@100P,R@1,max F1\n";
  for (const Json& t : trials) {
    const Json& m = t["metrics"];
    expected += std::to_string(t["trial"].get<size_t>()) + "," + t["params"]["vt_match_threshold"].dump() + "," +
                fixed(m["auc"].get<double>(), 3) + "," + fixed(m["r_at_100p"].get<double>(), 3) + "," +
                fixed(m["recall_at_1"].get<double>(), 3) + "," + fixed(m["max_f1"].get<double>(), 3) + "\n";
  }
  EXPECT_EQ(r.out, expected);
  EXPECT_TRUE(has(r.out, "\n0,0.02,")) << r.out;  // the grid's trial 0 is the first value
  EXPECT_TRUE(has(r.out, "\n1,0.05,")) << r.out;

  // Twelve digits and the learning counts: the log's numbers.
  const Result j = run("table --format json --digits 12 --rows descriptor,mode,options.vt_shift_match "
                       "--metrics retrieval.auc,learning.tp,learning.fp,learning.precision " + tune.string());
  ASSERT_EQ(j.status, 0) << j.err;
  const Json rows = Json::parse(j.out)["rows"];
  ASSERT_EQ(rows.size(), 2u);
  for (size_t i = 0; i < rows.size(); ++i) {
    const Json& m = trials[i]["metrics"];
    EXPECT_EQ(rows[i][0], "trial-" + std::to_string(trials[i]["trial"].get<size_t>()));
    EXPECT_EQ(rows[i][1], "retrieval");
    EXPECT_EQ(rows[i][2], sweep["base_options"]["vt_shift_match"].dump());  // not searched: the base's
    EXPECT_NEAR(rows[i][3].get<double>(), m["auc"].get<double>(), 1e-12);
    EXPECT_EQ(rows[i][4], m["tp"]);
    EXPECT_EQ(rows[i][5], m["fp"]);
    EXPECT_NEAR(rows[i][6].get<double>(), m["precision"].get<double>(), 1e-12);
  }

  // A bench folder of the same world goes into one table with it (one
  // dataset); a bench folder of another world does not.
  const fs::path bench = fresh("bench_default_world"), other_world = smallRun("bench");
  const fs::path intensity =
      config("intensity.json", R"({"descriptor": "intensity_profile", "options": {}, "source": "test"})");
  ASSERT_EQ(run("bench --quiet --config " + intensity.string() + " --out " + bench.string()).status, 0);
  const Result both = run("table --format csv --rows descriptor,mode --metrics retrieval.auc " + bench.string() + " " +
                          tune.string());
  ASSERT_EQ(both.status, 0) << both.err;
  const double bench_auc = results(bench)["runs"][0]["retrieval"]["auc"].get<double>();
  std::string rows_of_both = "descriptor,mode,AUC\nintensity,retrieval+learning," + fixed(bench_auc, 3) + "\n";
  for (const Json& t : trials)
    rows_of_both += "trial-" + std::to_string(t["trial"].get<size_t>()) + ",retrieval," +
                    fixed(t["metrics"]["auc"].get<double>(), 3) + "\n";
  EXPECT_EQ(both.out, rows_of_both);
  const Result mixed = run("table --rows descriptor " + other_world.string() + " " + tune.string());
  EXPECT_EQ(mixed.status, 4);
  EXPECT_EQ(lines(mixed.err), 1u) << mixed.err;
  EXPECT_TRUE(has(mixed.err, tune.string() + ": dataset 'synthetic 320x240' differs from 'synthetic 160x120'"))
      << mixed.err;

  // A tune folder that has not finished a trial yet.
  const fs::path empty = fresh("tune_empty");
  fs::copy(tune, empty, fs::copy_options::recursive);
  const std::string log = slurp(tune / "trials.jsonl");
  std::ofstream(empty / "trials.jsonl", std::ios::trunc) << log.substr(0, log.find('\n') + 1);
  const Result e = run("table " + empty.string());
  EXPECT_EQ(e.status, 4);
  EXPECT_EQ(e.err, "ratvision: error: " + empty.string() + ": no finished trial in trials.jsonl\n");
}

// Degenerate configs on real data (Nordland summer/winter): one template for
// everything and a new template every frame score at chance in learning
// mode, and the paper table never marks either best against the
// single-image SeqSLAM preset.
TEST(TableCli, DegenerateConfigsOnRealDataScoreAtChanceAndAreNeverBest) {
  const fs::path data = sharedData("nordland-64x32");
  RATVISION_REQUIRE_SHARED_DATA(data);
  const fs::path one = config("one_template.json",
                              R"({"descriptor": "intensity_profile", "options": {"vt_match_threshold": 1e6}})");
  const fs::path every = config("every_frame.json",
                                R"({"descriptor": "intensity_profile", "options": {"vt_match_threshold": 0}})");
  const std::string posing = " --quiet --ref " + (data / "summer").string() + " --query " + (data / "winter").string() +
                             " --gt " + (data / "ground_truth.csv").string();
  const fs::path a = fresh("degenerate_one"), b = fresh("degenerate_every"), c = fresh("degenerate_seqslam");
  ASSERT_EQ(run("bench" + posing + " --config " + one.string() + " --out " + a.string()).status, 0);
  ASSERT_EQ(run("bench" + posing + " --config " + every.string() + " --out " + b.string()).status, 0);
  ASSERT_EQ(run("bench" + posing + " --preset milford2012_seqslam --out " + c.string()).status, 0);
  const Json l1 = results(a)["runs"][0]["learning"], l2 = results(b)["runs"][0]["learning"];
  EXPECT_EQ(l1["templates"].get<int>(), 1);
  EXPECT_EQ(l2["tp"].get<int>() + l2["fp"].get<int>(), 0);  // no claim at all
  // One template: every query frame claims frame 0's place. At chance (the
  // old "any frame of the template" rule gave recall 1.0 and precision 0.5).
  const double p = l1["precision"].get<double>(), r = l1["recall"].get<double>();
  EXPECT_LT(p, 3 * l1["chance_precision"].get<double>()) << p;
  EXPECT_LT(r, 3 * l1["chance_recall"].get<double>()) << r;
  EXPECT_LT(r, 0.01);
  // The summer traversal's own claims are counted apart, not as false positives.
  EXPECT_GT(l1["reference_claims"].get<int>(), 1000);
  EXPECT_LT(l1["fp"].get<int>(), 1200);
  const Result t = run("table " + a.string() + " " + b.string() + " " + c.string() + " --style paper --format json");
  ASSERT_EQ(t.status, 0) << t.err;
  const Json table = Json::parse(t.out);
  ASSERT_EQ(table["rows"].size(), 3u) << t.out;
  for (size_t row : {0u, 1u})
    for (const auto& best : table["best"][row]) EXPECT_FALSE(best.get<bool>()) << t.out;
}

}  // namespace
