// The table model: run folders read into runs, runs into rows, columns and
// best marks (the formats are in table_format.cpp).
#include "eval/table.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "eval/result_files.h"
#include "eval/tune.h"

namespace ratvision::eval {
namespace fs = std::filesystem;
namespace {

// The known metrics: header and which way is better. Any other numeric
// path of a run entry can be shown too, under its path and never marked.
struct MetricInfo {
  const char* path;
  const char* header;
  Better better;
};
constexpr Better kHi = Better::kHigher, kLo = Better::kLower, kNo = Better::kNone;
// A count of false positives is never marked: a method that claims nothing
// has the fewest (docs/tables.md, "Best values").
constexpr MetricInfo kMetrics[] = {
    {"queries", "queries", kNo},
    {"retrieval.auc", "AUC", kHi},
    {"retrieval.r_at_100p", "R@100P", kHi},
    {"retrieval.recall_at_1", "R@1", kHi},
    {"retrieval.recall_at_5", "R@5", kHi},
    {"retrieval.recall_at_10", "R@10", kHi},
    {"retrieval.max_f1", "max F1", kHi},
    {"retrieval.extended_precision", "EP", kHi},
    {"retrieval.precision_at_threshold", "P@threshold", kHi},
    {"retrieval.recall_at_threshold", "R@threshold", kHi},
    {"retrieval.soft_matches", "soft matches", kNo},
    {"retrieval.chance.auc", "AUC chance", kNo},
    {"retrieval.chance.r_at_100p", "R@100P chance", kNo},
    {"retrieval.chance.recall_at_1", "R@1 chance", kNo},
    {"retrieval.chance.recall_at_5", "R@5 chance", kNo},
    {"retrieval.chance.recall_at_10", "R@10 chance", kNo},
    {"retrieval.chance.max_f1", "max F1 chance", kNo},
    {"retrieval.chance.extended_precision", "EP chance", kNo},
    {"learning.expected", "expected", kNo},
    {"learning.tp", "TP", kHi},
    {"learning.fp", "FP", kNo},
    {"learning.fn", "FN", kLo},
    {"learning.f1", "F1", kHi},
    {"learning.precision", "precision", kHi},
    {"learning.recall", "recall", kHi},
    {"learning.soft_claims", "soft claims", kNo},
    {"learning.reference_claims", "reference claims", kNo},
    {"learning.chance_precision", "precision chance", kNo},
    {"learning.chance_recall", "recall chance", kNo},
    {"learning.templates", "templates", kNo},
    {"timings.ms_per_frame", "ms/frame", kLo},
    {"front_end.expected", "expected", kNo},
    {"front_end.lc_tp", "FE TP", kHi},
    {"front_end.lc_fp", "FE FP", kNo},
    {"front_end.lc_precision", "FE P", kHi},
    {"front_end.lc_recall", "FE R", kHi},
    {"front_end.chance_precision", "FE P chance", kNo},
    {"front_end.chance_recall", "FE R chance", kNo},
    {"map.expected", "expected", kNo},
    {"map.lc_tp", "map TP", kHi},
    {"map.lc_fp", "map FP", kNo},
    {"map.lc_precision", "map P", kHi},
    {"map.lc_recall", "map R", kHi},
    {"map.chance_precision", "map P chance", kNo},
    {"map.chance_recall", "map R chance", kNo},
    {"map.experiences", "experiences", kNo},
    {"map.ate_rmse_m", "ATE m", kLo},
    {"map.ate_max_m", "ATE max m", kLo},
    {"timings.backend_ms_per_frame", "backend ms/frame", kLo},
    {"timings.map_ms_per_frame", "map ms/frame", kLo},
};
// --chance: each metric that has a chance value is followed by it.
constexpr std::pair<const char*, const char*> kChanceOf[] = {
    {"retrieval.auc", "retrieval.chance.auc"},
    {"retrieval.r_at_100p", "retrieval.chance.r_at_100p"},
    {"retrieval.recall_at_1", "retrieval.chance.recall_at_1"},
    {"retrieval.recall_at_5", "retrieval.chance.recall_at_5"},
    {"retrieval.recall_at_10", "retrieval.chance.recall_at_10"},
    {"retrieval.max_f1", "retrieval.chance.max_f1"},
    {"retrieval.extended_precision", "retrieval.chance.extended_precision"},
    {"learning.precision", "learning.chance_precision"},
    {"learning.recall", "learning.chance_recall"},
    {"front_end.lc_precision", "front_end.chance_precision"},
    {"front_end.lc_recall", "front_end.chance_recall"},
    {"map.lc_precision", "map.chance_precision"},
    {"map.lc_recall", "map.chance_recall"},
};
const std::vector<std::string> kBenchMetrics = {"queries",     "retrieval.auc", "retrieval.r_at_100p",
                                                "retrieval.recall_at_1", "learning.tp", "learning.fp",
                                                "learning.fn", "learning.precision", "learning.recall"};
const std::vector<std::string> kSlamMetrics = {"front_end.lc_precision", "front_end.lc_recall", "map.lc_tp",
                                               "map.lc_fp",  "map.lc_precision", "map.lc_recall", "map.ate_rmse_m"};
// A tune folder's: those of its sweep's mode.
const std::vector<std::string> kTuneRetrievalMetrics = {"retrieval.auc", "retrieval.r_at_100p",
                                                        "retrieval.recall_at_1", "retrieval.max_f1"};
const std::vector<std::string> kTuneLearningMetrics = {"learning.f1", "learning.precision", "learning.recall",
                                                       "learning.tp", "learning.fp", "learning.fn"};
// Where a trial's metrics (eval::trialMetrics) go in its run entry: where a bench run has them.
constexpr const char* kTrialRetrieval[] = {"auc", "r_at_100p", "recall_at_1", "max_f1"};
constexpr const char* kTrialLearning[] = {"f1", "precision", "recall", "tp", "fp", "fn", "templates"};
// The paper's Table 1: dataset, method, expected loop closures, TP, FP, FN, precision, recall.
const std::vector<std::string> kPaperMetrics = {"learning.expected", "learning.tp", "learning.fp",
                                                "learning.fn",       "learning.precision", "learning.recall"};
const char* const kNamedKeys = "folder, command, dataset, descriptor, preset, backend, mode, trial";

const MetricInfo* findMetric(const std::string& path) {
  for (const auto& m : kMetrics)
    if (path == m.path) return &m;
  return nullptr;
}

// The value at a dotted path ("learning.tp", "options.vt_match_threshold"), or nullptr.
const Json* atPath(const Json& j, const std::string& path) {
  const Json* at = &j;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!at->is_object()) return nullptr;
    const auto it = at->find(part);
    if (it == at->end()) return nullptr;
    at = &*it;
    if (dot == std::string::npos) return at;
    start = dot + 1;
  }
}

// The mode(s) a run was scored in: a tune trial's its sweep's; a slam run's
// learning (the store's learning-mode events drive the map); a bench run's
// those it has results of ("retrieval+learning", none when skipped).
const Json* modeValue(const TableRun& r, Json& scratch) {
  if (r.command == "tune") return atPath(r.context, "sweep.mode");
  if (r.command == "slam") return &(scratch = "learning");
  std::string modes;
  for (const char* m : {"retrieval", "learning"})
    if (r.run.contains(m) && r.run[m].is_object()) modes += (modes.empty() ? "" : "+") + std::string(m);
  return modes.empty() ? nullptr : &(scratch = modes);
}

// A row or column key's value in a run: the named keys, else a path in the
// run entry, else in the folder's context; nullptr when absent.
const Json* keyValue(const TableRun& r, const std::string& key, Json& scratch) {
  if (key == "folder") return &(scratch = r.folder);
  if (key == "command") return &(scratch = r.command);
  if (key == "dataset") return &(scratch = r.dataset);
  if (key == "descriptor") return atPath(r.run, r.command == "slam" ? "descriptor" : "label");
  if (key == "mode") return modeValue(r, scratch);
  if (const Json* v = atPath(r.run, key)) return v;
  return atPath(r.context, key);
}

// The file a run's values come from, for messages.
std::string sourceFile(const TableRun& r) {
  return r.folder + (r.command == "tune" ? "/trials.jsonl" : "/results.json");
}

// The text of a key in a run; nullopt when missing (absent or null).
std::optional<std::string> keyText(const TableRun& r, const std::string& key) {
  Json scratch;
  const Json* v = keyValue(r, key, scratch);
  if (!v || v->is_null()) return std::nullopt;
  if (v->is_string()) return v->get<std::string>();
  if (v->is_boolean()) return v->get<bool>() ? "true" : "false";
  if (v->is_number()) return formatNumber(v->get<double>());
  throwConfig("key '" + abbreviate(key) + "' is not a single value in " + sourceFile(r) + " (it is " +
              (v->is_object() ? "an object" : "an array") + "; name a field inside it, e.g. " + key + ".NAME)");
}

// A metric of a run; nullopt when missing (absent or null, as results.json
// writes a non-finite number).
std::optional<double> metricValue(const TableRun& r, const std::string& path) {
  const Json* v = atPath(r.run, path);
  if (!v || v->is_null()) return std::nullopt;
  if (!v->is_number())
    throwConfig("metric '" + abbreviate(path) + "' is not a number in " + sourceFile(r));
  return v->get<double>();
}

// A path without "." or ".." parts and without a trailing '/'.
fs::path trimmed(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  return p.filename().empty() ? p.parent_path() : p;
}

// The short name of a folder's dataset: "synthetic WxH", "PARENT REF/QUERY"
// for two traversals in one folder, else the last two parts of its path.
std::string datasetName(const Json& d) {
  const auto text = [&](const char* key) { return d.contains(key) && d[key].is_string() ? d[key].get<std::string>() : ""; };
  if (!text("name").empty()) return text("name");  // --name
  if (text("source") == "synthetic" && d.contains("synthetic")) {
    const Json& s = d["synthetic"];
    return "synthetic " + s.value("width", Json()).dump() + "x" + s.value("height", Json()).dump();
  }
  if (text("posing") == "two_traversals") {
    const fs::path ref = trimmed(text("ref")), query = trimmed(text("query"));
    const std::string pair = ref.filename().string() + "/" + query.filename().string();
    const bool together = ref.parent_path() == query.parent_path() && !ref.parent_path().filename().empty();
    return together ? ref.parent_path().filename().string() + " " + pair : pair;
  }
  if (d.value("replay", false)) return "replay " + trimmed(text("source")).filename().string();
  const fs::path source = trimmed(text("source"));
  const std::string parent = source.parent_path().filename().string();
  return parent.empty() ? source.filename().string() : parent + "/" + source.filename().string();
}

// A folder's dataset description as compared: without a slam run's choice
// of odometry, which is method, not data, and without the ground-truth
// counts that depend on the min gap (runs of one dataset at two gaps are
// told apart by buildTable).
Json dataOf(Json dataset) {
  dataset.erase("odometry");
  if (dataset.contains("ground_truth") && dataset["ground_truth"].is_object()) {
    for (const char* k : {"pairs", "hard_pairs", "ignored_within_gap", "dropped_by_gap"}) dataset["ground_truth"].erase(k);
  }
  return dataset;
}

// The min gap a run was scored with, as text ("" when not recorded).
std::string gapOf(const TableRun& r) {
  const Json* gap = atPath(r.context, "config.min_gap");
  return gap && gap->is_number_integer() ? gap->dump() : "";
}

[[noreturn]] void incomplete(const fs::path& file, const std::string& what) {
  throwInput(file.string() + ": incomplete results.json: " + what);
}

// A tune folder's finished trials, each a run entry as a bench run's: label
// trial-N, the full options (the base with the trial's params), the metrics
// under retrieval and learning, the raw ones under metrics.
std::vector<TableRun> readTuneFolder(const fs::path& folder) {
  const std::string name = folder.string();
  const fs::path file = folder / "trials.jsonl";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec))) throwInput(name + ": no trials.jsonl (not a tune folder `ratvision tune` made)");
  const TrialLog log = readTrialLog(file);  // the one checked reader: a folder, a pipe or a damaged line is an input error
  const Json& sweep = log.sweep;
  if (!sweep.is_object()) throwInput(file.string() + ": no sweep (the first line is not a complete {\"sweep\": ...})");
  for (const char* k : {"descriptor", "mode"})
    if (!sweep.contains(k) || !sweep[k].is_string()) throwInput(file.string() + ": the sweep has no \"" + k + "\"");
  for (const char* k : {"base_options", "space", "dataset"})
    if (!sweep.contains(k) || !sweep[k].is_object())
      throwInput(file.string() + ": the sweep has no \"" + k + "\" object");
  if (log.trials.empty()) throwInput(name + ": no finished trial in trials.jsonl");
  const auto field = [](const Json& j, const char* k) { return j.contains(k) ? j[k] : Json(); };
  const Json context = {{"dataset", sweep["dataset"]},
                        {"config", {{"min_gap", field(sweep, "min_gap")}, {"store", field(sweep, "store")}}},
                        {"sweep", sweep}};
  std::vector<TableRun> runs;
  for (const Json& t : log.trials) {
    const size_t index = t["trial"].get<size_t>();
    const Json &params = t["params"], &metrics = t["metrics"];
    if (!params.is_object() || !metrics.is_object())
      throwInput(file.string() + ": trial " + std::to_string(index) + ": params and metrics must be objects");
    Json options = sweep["base_options"];
    for (const auto& [k, v] : params.items()) options[k] = v;
    Json run = {{"label", "trial-" + std::to_string(index)},
                {"descriptor", sweep["descriptor"]},
                {"preset", nullptr},
                {"trial", index},
                {"params", params},
                {"options", options},
                {"metrics", metrics},
                {"seconds", field(t, "seconds")},
                {"retrieval", Json::object()},
                {"learning", Json::object()}};
    for (const char* m : kTrialRetrieval)
      if (metrics.contains(m)) run["retrieval"][m] = metrics[m];
    for (const char* m : kTrialLearning)
      if (metrics.contains(m)) run["learning"][m] = metrics[m];
    runs.push_back({name, "tune", datasetName(sweep["dataset"]), dataOf(sweep["dataset"]), run, context});
  }
  return runs;
}

}  // namespace

std::vector<TableRun> readRunFolder(const fs::path& folder) {
  const std::string name = folder.string();
  std::error_code ec;
  if (!fs::exists(folder, ec)) throwInput(name + ": no such folder");
  if (!fs::is_directory(folder, ec)) throwInput(name + ": not a folder (give run folders)");
  const std::string command = runFolderCommand(folder);
  if (command.empty()) throwInput(name + ": not a RatVision run folder (no " + kRunMarker + " marker)");
  if (command == "tune") return readTuneFolder(folder);
  if (command != "bench" && command != "slam")
    throwInput(name + ": written by `ratvision " + abbreviate(command) +
               "`; tables read bench, slam and tune run folders");
  const fs::path file = folder / "results.json";
  if (!fs::exists(file, ec)) throwInput(name + ": no results.json (the run did not finish)");
  const Json j = readJsonFile(file, ErrorKind::kInput);
  if (!j.is_object()) incomplete(file, "not a JSON object");
  for (const char* k : {"dataset", "config"})
    if (!j.contains(k) || !j[k].is_object()) incomplete(file, std::string("no \"") + k + "\" object");
  if (!j.contains("runs") || !j["runs"].is_array() || j["runs"].empty()) incomplete(file, "no \"runs\"");
  const std::vector<const char*> required = command == "bench" ? std::vector<const char*>{"label", "descriptor"}
                                                               : std::vector<const char*>{"descriptor", "backend", "map"};
  Json context = j;
  context.erase("runs");
  const Json dataset = dataOf(j["dataset"]);
  std::vector<TableRun> runs;
  for (size_t i = 0; i < j["runs"].size(); ++i) {
    const Json& run = j["runs"][i];
    for (const char* k : required)
      if (!run.is_object() || !run.contains(k))
        incomplete(file, "run " + std::to_string(i) + " has no \"" + k + "\"");
    runs.push_back({name, command, datasetName(dataset), dataset, run, context});
  }
  return runs;
}

Table buildTable(const std::vector<TableRun>& input, const TableSpec& spec) {
  if (input.empty()) throwConfig("no runs to tabulate");
  // Runs of one dataset scored with different min gaps are different
  // datasets to compare: "NAME (gap N)", unless the gap is a key already.
  std::vector<TableRun> runs = input;
  std::map<std::string, std::set<std::string>> gaps_of;
  const bool gap_key = spec.columns == "config.min_gap" || std::count(spec.rows.begin(), spec.rows.end(), "config.min_gap");
  for (const auto& r : runs)
    if (!gap_key && !gapOf(r).empty()) gaps_of[r.dataset].insert(gapOf(r));
  for (auto& r : runs) {
    if (gaps_of[r.dataset].size() > 1 && !gapOf(r).empty()) r.dataset += " (gap " + gapOf(r) + ")";
  }
  if (spec.paper && (!spec.rows.empty() || !spec.columns.empty() || !spec.metrics.empty()))
    throwConfig("--style paper fixes the rows (dataset, method) and metrics: drop --rows, --columns and --metrics");
  if (!spec.columns.empty() && std::count(spec.rows.begin(), spec.rows.end(), spec.columns))
    throwConfig("key '" + abbreviate(spec.columns) + "' is both in --rows and --columns");
  if (spec.digits && (*spec.digits < 0 || *spec.digits > 12)) throwConfig("digits must be in [0, 12]");
  const int digits = spec.digits.value_or(spec.paper ? 1 : 3);

  // Adds the items of `list` that are not in `to` yet, in order.
  const auto add = [](std::vector<std::string>& to, const std::vector<std::string>& list) {
    for (const auto& k : list)
      if (std::find(to.begin(), to.end(), k) == to.end()) to.push_back(k);
  };
  bool any_bench = false, any_slam = false;
  std::vector<std::string> tune_folders;  // distinct, in order
  std::vector<std::string> names;         // distinct dataset names, in order
  std::map<std::string, const TableRun*> first_of_name;
  for (const auto& r : runs) {
    if (spec.paper && r.command != "bench")
      throwInput(r.folder + ": a " + r.command +
                 " run folder; --style paper reads the learning-mode runs of `ratvision bench`");
    if (r.command == "tune") {
      add(tune_folders, {r.folder});
    } else {
      (r.command == "bench" ? any_bench : any_slam) = true;
    }
    const auto [it, added] = first_of_name.emplace(r.dataset, &r);
    if (added) names.push_back(r.dataset);
    if (it->second->dataset_json != r.dataset_json)
      throwInput(r.folder + ": its dataset '" + r.dataset + "' is not the data of " + it->second->folder +
                 " under the same name (images, ground truth or synthetic options differ)");
  }

  std::vector<std::string> keys = spec.rows, metrics = spec.metrics;
  if (spec.paper) {
    keys = {"dataset", "descriptor"};
    metrics = kPaperMetrics;
  }
  if (keys.empty()) {
    // dataset, descriptor, backend, the tune folder when trial numbers of
    // several sweeps meet, trial and the searched options: those that tell
    // runs apart, but the pivoted one.
    std::vector<std::string> defaults;
    if (names.size() > 1) defaults.push_back("dataset");
    if (any_bench || any_slam) defaults.push_back("descriptor");
    if (any_slam) defaults.push_back("backend");
    if (tune_folders.size() > 1) defaults.push_back("folder");
    if (!tune_folders.empty()) defaults.push_back("trial");
    for (const auto& r : runs) {
      const Json* space = r.command == "tune" ? atPath(r.context, "sweep.space") : nullptr;
      if (space && space->is_object())
        for (const auto& [k, unused] : space->items()) add(defaults, {"options." + k});
    }
    for (const auto& k : defaults)
      if (spec.columns != k) keys.push_back(k);
    if (keys.empty()) keys.push_back("dataset");
  }
  if (metrics.empty()) {
    if (any_bench) add(metrics, kBenchMetrics);
    if (any_slam) add(metrics, kSlamMetrics);
    for (const auto& r : runs) {
      const Json* mode = r.command == "tune" ? atPath(r.context, "sweep.mode") : nullptr;
      if (mode) add(metrics, *mode == "learning" ? kTuneLearningMetrics : kTuneRetrievalMetrics);
    }
  }
  if (spec.chance) {
    std::vector<std::string> with_chance;
    for (const auto& m : metrics) {
      with_chance.push_back(m);
      for (const auto& [path, chance] : kChanceOf)
        if (m == path) add(with_chance, {chance});
    }
    metrics = with_chance;
  }
  const bool dataset_key = std::count(keys.begin(), keys.end(), "dataset") > 0;
  if (!dataset_key && spec.columns != "dataset" && names.size() > 1) {
    for (const auto& r : runs)
      if (r.dataset != names[0])
        throwInput(r.folder + ": dataset '" + r.dataset + "' differs from '" + names[0] + "' of " + runs[0].folder +
                   "; add dataset to --rows or --columns to compare datasets");
  }

  // Every key and metric the user named is in some run (a typo is in none);
  // a default one may be in none (every run skipped): its cells are missing.
  std::vector<std::string> named_keys = spec.rows;
  if (!spec.columns.empty()) named_keys.push_back(spec.columns);
  for (const auto& k : named_keys) {
    Json scratch;
    if (std::none_of(runs.begin(), runs.end(), [&](const TableRun& r) { return keyValue(r, k, scratch) != nullptr; }))
      throwConfig("key '" + abbreviate(k) + "' is in none of the runs; keys: " + kNamedKeys +
                  ", or a path in a run such as options.NAME or config.NAME (docs/tables.md)");
  }
  std::vector<bool> integer(metrics.size(), true);
  for (size_t m = 0; m < metrics.size(); ++m) {
    if (!spec.metrics.empty() &&
        std::none_of(runs.begin(), runs.end(), [&](const TableRun& r) { return atPath(r.run, metrics[m]); }))
      throwConfig("metric '" + abbreviate(metrics[m]) +
                  "' is in none of the runs; a metric is a path in a run, such as retrieval.auc, "
                  "learning.tp or map.lc_recall (docs/tables.md lists them)");
    for (const auto& r : runs) {
      const Json* v = atPath(r.run, metrics[m]);
      if (v && !v->is_null() && !v->is_number_integer()) integer[m] = false;
    }
  }

  // Pivot values, then rows in order of first appearance, grouped by their first key.
  std::vector<std::optional<std::string>> pivots;
  std::vector<size_t> pivot_of(runs.size(), 0);
  for (size_t i = 0; i < runs.size() && !spec.columns.empty(); ++i) {
    const auto v = keyText(runs[i], spec.columns);
    const auto it = std::find(pivots.begin(), pivots.end(), v);
    pivot_of[i] = static_cast<size_t>(it - pivots.begin());
    if (it == pivots.end()) pivots.push_back(v);
  }
  if (pivots.empty()) pivots.push_back(std::nullopt);
  using RowKey = std::vector<std::optional<std::string>>;
  std::vector<RowKey> row_keys;
  std::vector<size_t> row_of(runs.size());
  for (size_t i = 0; i < runs.size(); ++i) {
    RowKey k;
    for (const auto& key : keys) k.push_back(keyText(runs[i], key));
    const auto it = std::find(row_keys.begin(), row_keys.end(), k);
    row_of[i] = static_cast<size_t>(it - row_keys.begin());
    if (it == row_keys.end()) row_keys.push_back(k);
  }
  std::vector<size_t> order(row_keys.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto group_rank = [&](size_t row) {
    for (size_t i = 0; i < row_keys.size(); ++i)
      if (row_keys[i][0] == row_keys[row][0]) return i;
    return row;
  };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return group_rank(a) < group_rank(b); });
  std::vector<size_t> position(order.size());
  for (size_t i = 0; i < order.size(); ++i) position[order[i]] = i;

  Table t;
  t.key_columns = keys.size();
  for (const auto& k : keys) {
    TableColumn c;
    c.header = spec.paper ? (k == "dataset" ? "Dataset" : "Method") : k;
    t.columns.push_back(c);
  }
  for (const auto& p : pivots) {
    for (size_t m = 0; m < metrics.size(); ++m) {
      TableColumn c;
      c.metric = true;
      c.integer = integer[m];
      const MetricInfo* info = findMetric(metrics[m]);
      c.header = info ? info->header : metrics[m];
      c.better = info ? info->better : Better::kNone;
      if (spec.paper) {
        c.percent = metrics[m] == "learning.precision" || metrics[m] == "learning.recall";
        c.header = metrics[m] == "learning.expected" ? "Expected loop closures"
                   : c.percent                       ? (metrics[m] == "learning.precision" ? "Precision" : "Recall")
                                                     : c.header;
      }
      if (!spec.columns.empty()) c.header = p.value_or("–") + " " + c.header;
      t.columns.push_back(c);
    }
  }
  t.rows.assign(row_keys.size(), std::vector<TableCell>(t.columns.size()));
  for (size_t r = 0; r < row_keys.size(); ++r) {
    for (size_t k = 0; k < keys.size(); ++k) {
      TableCell& cell = t.rows[position[r]][k];
      cell.present = row_keys[r][k].has_value();
      cell.text = row_keys[r][k].value_or("");
    }
  }
  std::vector<const TableRun*> owner(row_keys.size() * pivots.size(), nullptr);
  for (size_t i = 0; i < runs.size(); ++i) {
    const TableRun*& o = owner[row_of[i] * pivots.size() + pivot_of[i]];
    if (o) {
      std::string list;
      for (const auto& k : keys) list += (list.empty() ? "" : ",") + k;
      throwConfig(runs[i].folder + " and " + o->folder + ": two runs give the same row (--rows " + list +
                  (spec.columns.empty() ? "" : ", --columns " + spec.columns) +
                  "); add a key that tells them apart, e.g. --rows " + list + ",folder");
    }
    o = &runs[i];
    for (size_t m = 0; m < metrics.size(); ++m) {
      const std::optional<double> v = metricValue(runs[i], metrics[m]);
      if (!v) continue;
      TableColumn& col = t.columns[keys.size() + pivot_of[i] * metrics.size() + m];
      TableCell& cell = t.rows[position[row_of[i]]][keys.size() + pivot_of[i] * metrics.size() + m];
      const double shown = col.percent ? *v * 100.0 : *v;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*f", col.integer ? 0 : digits, shown);
      cell.present = true;
      cell.text = col.integer ? formatNumber(shown) : buf;
      std::from_chars(cell.text.data(), cell.text.data() + cell.text.size(), cell.number);
    }
  }

  // The best of each metric column, among the rows of one dataset when the
  // rows name datasets (comparing TP across datasets would mean nothing).
  const auto dataset_col = std::find(keys.begin(), keys.end(), "dataset");
  for (size_t c = keys.size(); c < t.columns.size(); ++c) {
    if (t.columns[c].better == Better::kNone) continue;
    std::map<std::string, std::vector<TableCell*>> groups;
    for (auto& row : t.rows) {
      if (!row[c].present) continue;
      groups[dataset_col == keys.end() ? "" : row[dataset_col - keys.begin()].text].push_back(&row[c]);
    }
    for (auto& [name, cells] : groups) {
      if (cells.size() < 2) continue;  // one value is no comparison
      double best = cells[0]->number;
      for (const TableCell* cell : cells)
        best = t.columns[c].better == Better::kHigher ? std::max(best, cell->number) : std::min(best, cell->number);
      for (TableCell* cell : cells) cell->best = cell->number == best;
    }
  }
  return t;
}

}  // namespace ratvision::eval
