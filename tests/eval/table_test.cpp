// The table model on hand-made runs: best marks, rounding, missing cells,
// grouping, the formats' escaping, and every refusal; the run folder reader
// on folders written here.
#include "eval/table.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/error.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {

namespace fs = std::filesystem;
using ratvision::testing::has;

// A bench run of `label` on the dataset `dataset` with the given learning and retrieval fields.
TableRun benchRun(const std::string& label, const Json& learning, const Json& retrieval = Json::object(),
                  const std::string& dataset = "synthetic 160x120") {
  TableRun r;
  r.folder = "runs/" + dataset + "/" + label;
  r.command = "bench";
  r.dataset = dataset;
  r.dataset_json = {{"name", dataset}};
  r.run = {{"label", label}, {"descriptor", label}, {"preset", nullptr}, {"learning", learning}};
  if (!retrieval.empty()) r.run["retrieval"] = retrieval;
  r.context = {{"config", {{"min_gap", 50}}}};
  return r;
}

std::vector<std::string> texts(const Table& t, size_t column) {
  std::vector<std::string> out;
  for (const auto& row : t.rows) out.push_back(row[column].present ? row[column].text : "<missing>");
  return out;
}

std::vector<bool> bests(const Table& t, size_t column) {
  std::vector<bool> out;
  for (const auto& row : t.rows) out.push_back(row[column].best);
  return out;
}

template <class F>
std::string errorOf(F f, ErrorKind kind) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

TEST(Table, BestIsTheHighestOrLowestAndTiesAreAllMarked) {
  const std::vector<TableRun> runs = {
      benchRun("a", {{"expected", 10}, {"tp", 7}, {"fp", 3}, {"fn", 3}}),
      benchRun("b", {{"expected", 10}, {"tp", 9}, {"fp", 3}, {"fn", 1}}),
      benchRun("c", {{"expected", 10}, {"tp", 9}, {"fp", 5}, {"fn", 1}}),
  };
  TableSpec spec;
  spec.metrics = {"learning.expected", "learning.tp", "learning.fp", "learning.fn"};
  const Table t = buildTable(runs, spec);
  ASSERT_EQ(t.columns.size(), 5u);
  EXPECT_EQ(t.key_columns, 1u);
  EXPECT_EQ(texts(t, 0), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(bests(t, 1), (std::vector<bool>{false, false, false}));  // expected: no better way
  EXPECT_EQ(bests(t, 2), (std::vector<bool>{false, true, true}));    // TP: higher, a tie
  // FP is never marked: a method that claims nothing would win it.
  EXPECT_EQ(bests(t, 3), (std::vector<bool>{false, false, false}));
  EXPECT_EQ(bests(t, 4), (std::vector<bool>{false, true, true}));    // FN: lower
  EXPECT_EQ(t.columns[2].header, "TP");
  EXPECT_TRUE(t.columns[2].integer);
}

TEST(Table, ChanceFollowsEachMetricThatHasOneAndIsNeverMarked) {
  const Json chance = {{"auc", 0.01}, {"recall_at_1", 0.02}};
  std::vector<TableRun> runs = {
      benchRun("a", {{"tp", 3}, {"precision", 0.5}, {"chance_precision", 0.1}}, {{"auc", 0.9}, {"recall_at_1", 0.8}, {"chance", chance}}),
      benchRun("b", {{"tp", 2}, {"precision", 0.4}, {"chance_precision", 0.3}}, {{"auc", 0.7}, {"recall_at_1", 0.6}, {"chance", chance}})};
  TableSpec spec;
  spec.metrics = {"retrieval.auc", "learning.tp", "learning.precision"};
  spec.chance = true;
  const Table t = buildTable(runs, spec);
  ASSERT_EQ(t.columns.size(), 6u);
  EXPECT_EQ(t.columns[1].header, "AUC");
  EXPECT_EQ(t.columns[2].header, "AUC chance");
  EXPECT_EQ(t.columns[3].header, "TP");  // no chance value
  EXPECT_EQ(t.columns[5].header, "precision chance");
  EXPECT_EQ(texts(t, 2), (std::vector<std::string>{"0.010", "0.010"}));
  EXPECT_EQ(texts(t, 5), (std::vector<std::string>{"0.100", "0.300"}));
  EXPECT_EQ(bests(t, 5), (std::vector<bool>{false, false}));
  EXPECT_EQ(bests(t, 1), (std::vector<bool>{true, false}));
  spec.chance = false;
  EXPECT_EQ(buildTable(runs, spec).columns.size(), 4u);
}

TEST(Table, OneDatasetAtTwoMinGapsIsTwoDatasetsSideBySide) {
  std::vector<TableRun> runs = {benchRun("a", {{"tp", 5}}), benchRun("b", {{"tp", 7}}), benchRun("a", {{"tp", 2}}),
                                benchRun("b", {{"tp", 1}})};
  runs[2].context["config"]["min_gap"] = 10;
  runs[3].context["config"]["min_gap"] = 10;
  runs[2].folder = runs[3].folder = "runs/gap10";
  TableSpec spec;
  spec.metrics = {"learning.tp"};
  const Table t = buildTable(runs, spec);
  // dataset becomes a row key: the name with its gap; best within each.
  EXPECT_EQ(formatCsv(t), "dataset,descriptor,TP\nsynthetic 160x120 (gap 50),a,5\nsynthetic 160x120 (gap 50),b,7\n"
                          "synthetic 160x120 (gap 10),a,2\nsynthetic 160x120 (gap 10),b,1\n");
  EXPECT_EQ(bests(t, 2), (std::vector<bool>{false, true, true, false}));
}

TEST(Table, RoundingFollowsDigitsAndBestComparesWhatIsShown) {
  const std::vector<TableRun> runs = {
      benchRun("a", Json::object(), {{"auc", 0.98341}, {"r_at_100p", 0.5}}),
      benchRun("b", Json::object(), {{"auc", 0.98309}, {"r_at_100p", 0.12345}}),
  };
  TableSpec spec;
  spec.metrics = {"retrieval.auc", "retrieval.r_at_100p"};
  Table t = buildTable(runs, spec);
  EXPECT_EQ(texts(t, 1), (std::vector<std::string>{"0.983", "0.983"}));
  EXPECT_EQ(bests(t, 1), (std::vector<bool>{true, true}));  // equal as printed: both marked
  EXPECT_EQ(texts(t, 2), (std::vector<std::string>{"0.500", "0.123"}));
  EXPECT_DOUBLE_EQ(t.rows[1][2].number, 0.123);
  spec.digits = 4;
  t = buildTable(runs, spec);
  EXPECT_EQ(texts(t, 1), (std::vector<std::string>{"0.9834", "0.9831"}));
  EXPECT_EQ(bests(t, 1), (std::vector<bool>{true, false}));
  EXPECT_EQ(texts(t, 2), (std::vector<std::string>{"0.5000", "0.1235"}));  // 0.12345 is just above in binary
  spec.digits = 0;
  t = buildTable(runs, spec);
  EXPECT_EQ(texts(t, 2), (std::vector<std::string>{"0", "0"}));
}

TEST(Table, MissingCellsAreMissingInEveryFormatAndNeverBest) {
  // b's AUC is null (a non-finite value in results.json); c has no retrieval at all (a skipped run).
  const std::vector<TableRun> runs = {
      benchRun("a", {{"tp", 0}}, {{"auc", 0.25}}),
      benchRun("b", {{"tp", 2}}, {{"auc", nullptr}}),
      benchRun("c", Json::object()),
  };
  TableSpec spec;
  spec.metrics = {"retrieval.auc", "learning.tp"};
  const Table t = buildTable(runs, spec);
  EXPECT_EQ(texts(t, 1), (std::vector<std::string>{"0.250", "<missing>", "<missing>"}));
  EXPECT_EQ(texts(t, 2), (std::vector<std::string>{"0", "2", "<missing>"}));
  EXPECT_EQ(bests(t, 1), (std::vector<bool>{false, false, false}));  // one value is no comparison
  EXPECT_EQ(bests(t, 2), (std::vector<bool>{false, true, false}));
  EXPECT_EQ(formatMarkdown(t),
            "| descriptor |   AUC |    TP |\n"
            "|:-----------|------:|------:|\n"
            "| a          | 0.250 |     0 |\n"
            "| b          |     – | **2** |\n"
            "| c          |     – |     – |\n");
  EXPECT_EQ(formatCsv(t), "descriptor,AUC,TP\na,0.250,0\nb,,2\nc,,\n");
  EXPECT_EQ(formatJson(t),
            "{\n  \"columns\": [\"descriptor\",\"AUC\",\"TP\"],\n  \"rows\": [\n"
            "    [\"a\",0.25,0],\n    [\"b\",null,2],\n    [\"c\",null,null]\n  ],\n  \"best\": [\n"
            "    [false,false,false],\n    [false,false,true],\n    [false,false,false]\n  ]\n}\n");
  EXPECT_TRUE(has(formatLatex(t), "b & -- & \\textbf{2} \\\\\n"));
}

TEST(Table, LatexIsBooktabsWithSpecialCharactersEscaped) {
  EXPECT_EQ(latexEscape("intensity_profile"), "intensity\\_profile");
  EXPECT_EQ(latexEscape("a&b%c$d#e{f}g~h^i\\j"),
            "a\\&b\\%c\\$d\\#e\\{f\\}g\\textasciitilde{}h\\textasciicircum{}i\\textbackslash{}j");
  const std::vector<TableRun> runs = {benchRun("ft_profile", {{"tp", 3}}), benchRun("gabor_grid", {{"tp", 1}})};
  TableSpec spec;
  spec.metrics = {"learning.tp"};
  EXPECT_EQ(formatLatex(buildTable(runs, spec)),
            "\\begin{tabular}{lr}\n\\toprule\ndescriptor & TP \\\\\n\\midrule\n"
            "ft\\_profile & \\textbf{3} \\\\\ngabor\\_grid & 1 \\\\\n\\bottomrule\n\\end{tabular}\n");
}

TEST(Table, CsvQuotesFieldsWithCommasQuotesAndLineBreaks) {
  const std::vector<TableRun> runs = {benchRun("a,\"b\"", {{"tp", 1}}), benchRun("two\nlines", {{"tp", 2}}),
                                      benchRun("plain", {{"tp", 3}})};
  TableSpec spec;
  spec.metrics = {"learning.tp"};
  EXPECT_EQ(formatCsv(buildTable(runs, spec)), "descriptor,TP\n\"a,\"\"b\"\"\",1\n\"two\nlines\",2\nplain,3\n");
}

TEST(Table, MarkdownEscapesPipes) {
  const std::vector<TableRun> runs = {benchRun("a|b", {{"tp", 1}})};
  TableSpec spec;
  spec.metrics = {"learning.tp"};
  EXPECT_TRUE(has(formatMarkdown(buildTable(runs, spec)), "| a\\|b       |   1 |\n"));
}

TEST(Table, SeveralDatasetsAreGroupedAndBestIsFoundWithinEach) {
  // Given interleaved; rows come out grouped by dataset in order of first appearance.
  const std::vector<TableRun> runs = {
      benchRun("a", {{"tp", 5}}, {}, "one"), benchRun("a", {{"tp", 50}}, {}, "two"),
      benchRun("b", {{"tp", 6}}, {}, "one"), benchRun("b", {{"tp", 40}}, {}, "two")};
  TableSpec spec;
  spec.metrics = {"learning.tp"};
  const Table t = buildTable(runs, spec);  // dataset becomes a row key by default
  ASSERT_EQ(t.key_columns, 2u);
  EXPECT_EQ(texts(t, 0), (std::vector<std::string>{"one", "one", "two", "two"}));
  EXPECT_EQ(texts(t, 1), (std::vector<std::string>{"a", "b", "a", "b"}));
  EXPECT_EQ(bests(t, 2), (std::vector<bool>{false, true, true, false}));  // 6 of one, 50 of two
  EXPECT_EQ(formatMarkdown(t),
            "| dataset | descriptor |     TP |\n"
            "|:--------|:-----------|-------:|\n"
            "| one     | a          |      5 |\n"
            "|         | b          |  **6** |\n"
            "| two     | a          | **50** |\n"
            "|         | b          |     40 |\n");
  EXPECT_TRUE(has(formatLatex(t), "& b & \\textbf{6} \\\\\n\\midrule\ntwo & a & \\textbf{50} \\\\\n"));
  EXPECT_TRUE(has(formatCsv(t), "one,b,6\ntwo,a,50\ntwo,b,40\n"));  // CSV repeats every key

  // A pivot: one column per dataset.
  spec.rows = {"descriptor"};
  spec.columns = "dataset";
  const Table p = buildTable(runs, spec);
  EXPECT_EQ(formatCsv(p), "descriptor,one TP,two TP\na,5,50\nb,6,40\n");
  EXPECT_EQ(bests(p, 1), (std::vector<bool>{false, true}));
  EXPECT_EQ(bests(p, 2), (std::vector<bool>{true, false}));

  // Pivoting a default row key takes it out of the rows.
  spec.rows.clear();
  spec.columns = "descriptor";
  EXPECT_EQ(formatCsv(buildTable(runs, spec)), "dataset,a TP,b TP\none,5,6\ntwo,50,40\n");
}

TEST(Table, PaperStyleHasTheColumnsOfTheFtRatSlamTable) {
  // The paper's Scene 1, traditional RatSLAM: 11 expected, TP 2, FP 12, FN 9 -> 14.3% and 18.2%.
  const std::vector<TableRun> runs = {
      benchRun("intensity_profile", {{"expected", 11}, {"tp", 2}, {"fp", 12}, {"fn", 9},
                                     {"precision", 2.0 / 14}, {"recall", 2.0 / 11}}, {}, "scene1"),
      benchRun("ft_profile", {{"expected", 11}, {"tp", 3}, {"fp", 1}, {"fn", 8},
                              {"precision", 3.0 / 4}, {"recall", 3.0 / 11}}, {}, "scene1")};
  TableSpec spec;
  spec.paper = true;
  const Table t = buildTable(runs, spec);
  EXPECT_EQ(formatMarkdown(t),
            "| Dataset | Method            | Expected loop closures |    TP |  FP |    FN | Precision |    Recall |\n"
            "|:--------|:------------------|-----------------------:|------:|----:|------:|----------:|----------:|\n"
            "| scene1  | intensity_profile |                     11 |     2 |  12 |     9 |     14.3% |     18.2% |\n"
            "|         | ft_profile        |                     11 | **3** |   1 | **8** | **75.0%** | **27.3%** |\n");
  EXPECT_EQ(formatCsv(t),
            "Dataset,Method,Expected loop closures,TP,FP,FN,Precision,Recall\n"
            "scene1,intensity_profile,11,2,12,9,14.3,18.2\nscene1,ft_profile,11,3,1,8,75.0,27.3\n");
  EXPECT_TRUE(has(formatLatex(t), "& \\textbf{75.0\\%} &"));
}

TEST(Table, KeysAreNamedOrPathsIntoTheRunOrItsFolder) {
  std::vector<TableRun> runs = {benchRun("a", {{"tp", 1}}), benchRun("a", {{"tp", 2}})};
  runs[0].run["options"] = {{"vt_match_threshold", 0.085}};
  runs[1].run["options"] = {{"vt_match_threshold", 0.1}};
  runs[1].context["config"]["min_gap"] = 20;
  TableSpec spec;
  spec.metrics = {"learning.tp"};
  spec.rows = {"descriptor", "options.vt_match_threshold", "config.min_gap", "preset"};
  const Table t = buildTable(runs, spec);
  EXPECT_EQ(formatCsv(t),
            "descriptor,options.vt_match_threshold,config.min_gap,preset,TP\na,0.085,50,,1\na,0.1,20,,2\n");
}

TEST(Table, RefusalsNameTheFolderKeyOrMetric) {
  const std::vector<TableRun> two_datasets = {benchRun("a", {{"tp", 1}}, {}, "one"),
                                              benchRun("b", {{"tp", 1}}, {}, "two")};
  TableSpec by_descriptor;
  by_descriptor.rows = {"descriptor"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(two_datasets, by_descriptor); }, ErrorKind::kInput),
                  "runs/two/b: dataset 'two' differs from 'one' of runs/one/a"));

  std::vector<TableRun> same_name = {benchRun("a", {{"tp", 1}}), benchRun("b", {{"tp", 1}})};
  same_name[1].folder = "other";
  same_name[1].dataset_json["ground_truth"] = "different";
  EXPECT_TRUE(has(errorOf([&] { buildTable(same_name, {}); }, ErrorKind::kInput),
                  "other: its dataset 'synthetic 160x120' is not the data of runs/synthetic 160x120/a"));

  std::vector<TableRun> twice = {benchRun("a", {{"tp", 1}}), benchRun("a", {{"tp", 2}})};
  twice[1].folder = "again";
  EXPECT_TRUE(has(errorOf([&] { buildTable(twice, {}); }, ErrorKind::kConfig),
                  "again and runs/synthetic 160x120/a: two runs give the same row"));

  const std::vector<TableRun> one = {benchRun("a", {{"tp", 1}})};
  TableSpec spec;
  spec.rows = {"descriptr"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(one, spec); }, ErrorKind::kConfig), "key 'descriptr' is in none"));
  spec = {};
  spec.metrics = {"learning.tpp"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(one, spec); }, ErrorKind::kConfig), "metric 'learning.tpp' is in none"));
  spec.metrics = {"learning"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(one, spec); }, ErrorKind::kConfig), "metric 'learning' is not a number"));
  spec = {};
  spec.rows = {"learning"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(one, spec); }, ErrorKind::kConfig), "key 'learning' is not a single value"));
  spec = {};
  spec.paper = true;
  spec.metrics = {"learning.tp"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(one, spec); }, ErrorKind::kConfig), "--style paper fixes"));
  spec = {};
  spec.rows = {"descriptor"};
  spec.columns = "descriptor";
  EXPECT_TRUE(has(errorOf([&] { buildTable(one, spec); }, ErrorKind::kConfig), "both in --rows and --columns"));

  std::vector<TableRun> slam = one;
  slam[0].command = "slam";
  slam[0].folder = "slamrun";
  spec = {};
  spec.paper = true;
  EXPECT_TRUE(has(errorOf([&] { buildTable(slam, spec); }, ErrorKind::kInput), "slamrun: a slam run folder"));
}

// A folder under the test's temporary root with the given marker and results.json ("" = none).
fs::path folderWith(const std::string& name, const std::string& marker, const std::string& results) {
  const fs::path dir = ratvision::testing::freshDir(name);
  if (!marker.empty()) ratvision::testing::writeFile(name + "/.ratvision-run", marker);
  if (!results.empty()) ratvision::testing::writeFile(name + "/results.json", results);
  return dir;
}

TEST(Table, ReadsRunFoldersAndRefusesAnythingElseNamingIt) {
  const std::string bench = R"({"id":"1","command":"bench"})";
  const std::string complete =
      R"({"dataset": {"posing": "two_traversals", "ref": "/d/nordland/summer/", "query": "/d/nordland/winter"},
          "config": {"min_gap": 50}, "runs": [{"label": "x", "descriptor": "orb", "preset": null}]})";
  const fs::path good = folderWith("good", bench, complete);
  const std::vector<TableRun> runs = readRunFolder(good);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].command, "bench");
  EXPECT_EQ(runs[0].dataset, "nordland summer/winter");
  EXPECT_EQ(runs[0].run["label"], "x");
  EXPECT_EQ(runs[0].context["config"]["min_gap"], 50);
  EXPECT_FALSE(runs[0].context.contains("runs"));

  const std::string slam_results =
      R"({"dataset": {"posing": "one_sequence", "source": "synthetic", "odometry": "visual",
                      "synthetic": {"width": 160, "height": 120}},
          "config": {}, "runs": [{"descriptor": "i", "backend": "cuf", "map": {}}]})";
  const std::vector<TableRun> slam = readRunFolder(folderWith("slam", R"({"id":"2","command":"slam"})", slam_results));
  EXPECT_EQ(slam[0].dataset, "synthetic 160x120");
  EXPECT_FALSE(slam[0].dataset_json.contains("odometry"));

  struct Case {
    fs::path folder;
    std::string message;
  };
  const std::string truncated = complete.substr(0, complete.size() / 2);
  const Case cases[] = {
      {ratvision::testing::tmpRoot() / "absent", "absent: no such folder"},
      {ratvision::testing::writeFile("plain_file", "x"), "plain_file: not a folder"},
      {folderWith("no_marker", "", complete), "no_marker: not a RatVision run folder (no .ratvision-run marker)"},
      {folderWith("synth", R"({"id":"3","command":"synth"})", ""), "synth: written by `ratvision synth`"},
      {folderWith("unfinished", bench, ""), "unfinished: no results.json"},
      {folderWith("truncated", bench, truncated), "truncated/results.json: invalid JSON"},
      {folderWith("no_runs", bench, R"({"dataset": {}, "config": {}, "runs": []})"),
       "no_runs/results.json: incomplete results.json: no \"runs\""},
      {folderWith("no_dataset", bench, R"({"config": {}, "runs": [{}]})"), "no \"dataset\" object"},
      {folderWith("bad_run", bench, R"({"dataset": {}, "config": {}, "runs": [{"label": "x"}]})"),
       "run 0 has no \"descriptor\""},
  };
  for (const Case& c : cases) {
    const std::string message = errorOf([&] { readRunFolder(c.folder); }, ErrorKind::kInput);
    EXPECT_TRUE(has(message, c.message));
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// A sweep of `mode` over vt_match_threshold on a synthetic world `width` wide.
Json sweepOf(const std::string& mode, int width = 160) {
  return {{"descriptor", "intensity_profile"},
          {"base_options", {{"vt_match_threshold", 0.1}, {"vt_shift_match", 4}}},
          {"space", {{"vt_match_threshold", {0.02, 0.05}}}},
          {"dataset", {{"posing", "one_sequence"}, {"source", "synthetic"},
                       {"synthetic", {{"width", width}, {"height", 120}}}}},
          {"metric", mode == "learning" ? "f1" : "auc"}, {"mode", mode}, {"strategy", "grid"},
          {"min_gap", 50}, {"store", "fast"}};
}

// Two finished trials (1, then 0) and a third cut short by a kill; a
// learning sweep's have no retrieval metrics (null, as trialMetrics writes them).
std::string trialsOf(const std::string& mode) {
  Json one = {{"trial", 1}, {"params", {{"vt_match_threshold", 0.05}}}, {"seconds", 1.5},
              {"metrics", {{"auc", 0.875}, {"r_at_100p", 0.25}, {"recall_at_1", 0.5}, {"max_f1", 0.625}, {"f1", 0.4},
                           {"precision", 0.5}, {"recall", 0.375}, {"tp", 3}, {"fp", 3}, {"fn", 5}, {"templates", 40}}}};
  Json zero = {{"trial", 0}, {"params", {{"vt_match_threshold", 0.02}}}, {"seconds", 2.5},
               {"metrics", {{"auc", 0.75}, {"r_at_100p", 0.125}, {"recall_at_1", 0.25}, {"max_f1", 0.5}, {"f1", 0.5},
                            {"precision", 0.75}, {"recall", 0.25}, {"tp", 2}, {"fp", 1}, {"fn", 6}, {"templates", 60}}}};
  if (mode == "learning")
    for (Json* t : {&one, &zero})
      for (const char* k : {"auc", "r_at_100p", "recall_at_1", "max_f1"}) (*t)["metrics"][k] = nullptr;
  return one.dump() + "\n" + zero.dump() + "\n" + R"({"trial":2,"params":{"vt_mat)";
}

// A folder with the tune marker and `log` as its trials.jsonl.
fs::path logFolder(const std::string& name, const std::string& log) {
  const fs::path dir = folderWith(name, R"({"id":"4","command":"tune"})", "");
  ratvision::testing::writeFile(name + "/trials.jsonl", log);
  return dir;
}

// A tune folder: trials.jsonl of the sweep line and `trials` after it.
fs::path tuneFolder(const std::string& name, const Json& sweep, const std::string& trials) {
  return logFolder(name, Json{{"sweep", sweep}}.dump() + "\n" + trials);
}

// A tune folder of the sweep's trials (trialsOf).
fs::path tuneFolder(const std::string& name, const Json& sweep) {
  return tuneFolder(name, sweep, trialsOf(sweep["mode"].get<std::string>()));
}

TEST(Table, TuneFolderTrialsAreRowsWithTheirOptionsAndTheMetricsOfTheirMode) {
  const std::vector<TableRun> runs = readRunFolder(tuneFolder("tune_retrieval", sweepOf("retrieval")));
  ASSERT_EQ(runs.size(), 2u);  // the line cut short is no trial
  EXPECT_EQ(runs[0].command, "tune");
  EXPECT_EQ(runs[0].dataset, "synthetic 160x120");
  EXPECT_EQ(runs[0].run["label"], "trial-1");
  EXPECT_EQ(runs[0].run["trial"], 1);
  EXPECT_EQ(runs[0].run["options"], Json({{"vt_match_threshold", 0.05}, {"vt_shift_match", 4}}));  // base + params
  EXPECT_EQ(runs[1].run["options"]["vt_match_threshold"], 0.02);
  EXPECT_EQ(runs[0].run["retrieval"]["auc"], 0.875);
  EXPECT_EQ(runs[0].run["learning"]["f1"], 0.4);
  EXPECT_EQ(runs[0].run["learning"]["fn"], 5);
  EXPECT_EQ(runs[0].context["config"]["min_gap"], 50);
  EXPECT_EQ(runs[0].context["sweep"]["metric"], "auc");
  // Rows: the trial and the searched option; metrics: retrieval's.
  const Table t = buildTable(runs, {});
  EXPECT_EQ(formatCsv(t),
            "trial,options.vt_match_threshold,AUC,R@100P,R@1,max F1\n"
            "1,0.05,0.875,0.250,0.500,0.625\n"
            "0,0.02,0.750,0.125,0.250,0.500\n");
  EXPECT_EQ(bests(t, 2), (std::vector<bool>{true, false}));
  TableSpec spec;
  spec.rows = {"descriptor", "options.vt_shift_match", "config.store", "sweep.strategy"};
  spec.metrics = {"learning.templates", "metrics.tp", "seconds"};
  EXPECT_EQ(formatCsv(buildTable(runs, spec)),
            "descriptor,options.vt_shift_match,config.store,sweep.strategy,templates,metrics.tp,seconds\n"
            "trial-1,4,fast,grid,40,3,1.500\ntrial-0,4,fast,grid,60,2,2.500\n");

  // A learning sweep: the learning metrics, F1 first.
  const Table l = buildTable(readRunFolder(tuneFolder("tune_learning", sweepOf("learning"))), {});
  EXPECT_EQ(formatCsv(l),
            "trial,options.vt_match_threshold,F1,precision,recall,TP,FP,FN\n"
            "1,0.05,0.400,0.500,0.375,3,3,5\n"
            "0,0.02,0.500,0.750,0.250,2,1,6\n");
  EXPECT_EQ(bests(l, 2), (std::vector<bool>{false, true}));  // F1: higher

  // Two sweeps: their trial numbers meet, so the folder comes first; the metrics of both modes.
  std::vector<TableRun> two = runs;
  const std::vector<TableRun> learning = readRunFolder(tuneFolder("tune_learning", sweepOf("learning")));
  ASSERT_TRUE(learning[0].run["retrieval"]["auc"].is_null());
  two.insert(two.end(), learning.begin(), learning.end());
  const Table both = buildTable(two, {});
  ASSERT_EQ(both.key_columns, 3u);
  EXPECT_EQ(both.columns[0].header, "folder");
  EXPECT_EQ(texts(both, 1), (std::vector<std::string>{"1", "0", "1", "0"}));
  ASSERT_EQ(both.columns.size(), 13u);
  EXPECT_EQ(both.columns[7].header, "F1");
  EXPECT_EQ(texts(both, 4), (std::vector<std::string>{"0.250", "0.125", "<missing>", "<missing>"}));  // learning: no R@100P
}

TEST(Table, ModeIsTheModesARunWasScoredIn) {
  std::vector<TableRun> runs = readRunFolder(tuneFolder("tune_mode_l", sweepOf("learning")));
  const std::vector<TableRun> retrieval = readRunFolder(tuneFolder("tune_mode_r", sweepOf("retrieval")));
  runs.insert(runs.end(), retrieval.begin(), retrieval.end());
  TableRun bench = benchRun("bench", {{"tp", 1}}, {{"auc", 0.5}}, runs[0].dataset);
  TableRun skipped = benchRun("skipped", Json::object(), {}, runs[0].dataset);
  skipped.run.erase("learning");
  TableRun slam = benchRun("slam", Json::object(), {}, runs[0].dataset);
  slam.command = "slam";
  slam.run = {{"descriptor", "slam"}, {"backend", "cuf"}, {"front_end", {{"tp", 4}}}};
  for (TableRun* r : {&bench, &skipped, &slam}) {
    r->dataset_json = runs[0].dataset_json;
    runs.push_back(*r);
  }
  TableSpec spec;
  spec.rows = {"folder", "descriptor", "mode"};
  spec.metrics = {"learning.tp"};
  const Table t = buildTable(runs, spec);
  EXPECT_EQ(texts(t, 2), (std::vector<std::string>{"learning", "learning", "retrieval", "retrieval",
                                                   "retrieval+learning", "<missing>", "learning"}));
  // A pivot on the mode.
  spec.rows = {"folder", "descriptor"};
  spec.columns = "mode";
  EXPECT_EQ(buildTable(runs, spec).columns[2].header, "learning TP");
}

TEST(Table, ADatasetNamedByTheUserKeepsItsName) {
  const Json results = {{"dataset", {{"posing", "two_traversals"}, {"ref", "/d/summer"}, {"query", "/d/winter"},
                                     {"name", "Nordland 0-1200"}}},
                        {"config", {{"min_gap", 50}}},
                        {"runs", {{{"label", "p"}, {"descriptor", "intensity_profile"}, {"learning", {{"tp", 1}}}}}}};
  const std::vector<TableRun> runs = readRunFolder(folderWith("named", R"({"id":"7","command":"bench"})", results.dump()));
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].dataset, "Nordland 0-1200");
}

TEST(Table, BenchAndTuneFoldersOfOneDatasetMakeOneTableOtherDataIsRefused) {
  const Json sweep = sweepOf("retrieval");
  const Json results = {{"dataset", sweep["dataset"]},
                        {"config", {{"min_gap", 50}}},
                        {"runs", {{{"label", "intensity_profile"}, {"descriptor", "intensity_profile"},
                                   {"preset", nullptr}, {"retrieval", {{"auc", 0.5}}}, {"learning", {{"tp", 1}}}}}}};
  std::vector<TableRun> runs = readRunFolder(folderWith("bench_of_tune", R"({"id":"5","command":"bench"})", results.dump()));
  const std::vector<TableRun> tune = readRunFolder(tuneFolder("tune_of_bench", sweep));
  runs.insert(runs.end(), tune.begin(), tune.end());
  TableSpec spec;
  spec.metrics = {"retrieval.auc"};
  EXPECT_EQ(formatCsv(buildTable(runs, spec)),
            "descriptor,trial,options.vt_match_threshold,AUC\n"
            "intensity_profile,,,0.500\ntrial-1,1,0.05,0.875\ntrial-0,0,0.02,0.750\n");
  // The default metrics: bench's, then the tune ones bench has not.
  const Table d = buildTable(runs, {});
  ASSERT_EQ(d.columns.size(), 13u);
  EXPECT_EQ(d.columns[3].header, "queries");
  EXPECT_EQ(d.columns[4].header, "AUC");
  EXPECT_EQ(d.columns[12].header, "max F1");

  // Another world in a table that names no dataset; one name for other data.
  std::vector<TableRun> other = runs;
  const std::vector<TableRun> small = readRunFolder(tuneFolder("tune_small", sweepOf("retrieval", 128)));
  other.insert(other.end(), small.begin(), small.end());
  spec.rows = {"descriptor"};
  EXPECT_TRUE(has(errorOf([&] { buildTable(other, spec); }, ErrorKind::kInput),
                  "tune_small: dataset 'synthetic 128x120' differs from 'synthetic 160x120' of "));
  Json radius = sweep;
  radius["dataset"]["ground_truth"] = {{"radius_m", 1.0}};
  std::vector<TableRun> renamed = runs;
  const std::vector<TableRun> wide = readRunFolder(tuneFolder("tune_radius", radius));
  renamed.insert(renamed.end(), wide.begin(), wide.end());
  EXPECT_TRUE(has(errorOf([&] { buildTable(renamed, {}); }, ErrorKind::kInput),
                  "tune_radius: its dataset 'synthetic 160x120' is not the data of "));
  spec = {};
  spec.paper = true;
  EXPECT_TRUE(has(errorOf([&] { buildTable(tune, spec); }, ErrorKind::kInput), "tune_of_bench: a tune run folder"));
}

TEST(Table, TuneFoldersWithoutAFinishedTrialAreRefusedNamingThem) {
  const Json sweep = sweepOf("retrieval");
  Json no_space = sweep;
  no_space.erase("space");
  const std::string sweep_line = Json{{"sweep", sweep}}.dump();
  struct Case {
    fs::path folder;
    std::string message;
  };
  const Case cases[] = {
      {folderWith("tune_no_log", R"({"id":"6","command":"tune"})", ""), "tune_no_log: no trials.jsonl"},
      {tuneFolder("tune_sweep_only", sweep, ""), "tune_sweep_only: no finished trial in trials.jsonl"},
      {tuneFolder("tune_cut", sweep, R"({"trial":0,"params":{})"), "tune_cut: no finished trial in trials.jsonl"},
      {tuneFolder("tune_no_space", no_space, trialsOf("retrieval")), "tune_no_space/trials.jsonl:1: missing sweep field 'space'"},
      {tuneFolder("tune_bad_line", sweep, "{\"trial\": \"x\"}\n"), "tune_bad_line/trials.jsonl:2: 'trial' must be an unsigned integer"},
      {logFolder("tune_empty", ""), "tune_empty/trials.jsonl: empty"},
      {logFolder("tune_half_sweep", sweep_line.substr(0, 20)), "tune_half_sweep/trials.jsonl:1: the sweep line is cut short"},
  };
  for (const Case& c : cases) {
    const std::string message = errorOf([&] { readRunFolder(c.folder); }, ErrorKind::kInput);
    EXPECT_TRUE(has(message, c.message)) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace ratvision::eval
