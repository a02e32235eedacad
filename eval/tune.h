#pragma once

// Descriptor tuning: a search space of option values, the trials it makes
// (a grid, or a seeded random draw from it), disjoint shards of the trials
// for schedulers, and the trial log (`trials.jsonl`, one JSON line per
// finished trial). Pure computation and file formats; `ratvision tune`
// (apps/) runs the trials through eval::runBenchmark.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/options.h"
#include "eval/benchmark.h"

namespace ratvision::eval {

/// One searched option and the values to try, in order.
struct SearchDimension {
  std::string key;
  std::vector<Json> values;
};

/// Most grid points a search space may describe (and so most trials of a
/// sweep): a million trials of the smallest world take days of CPU, and the
/// lists of a sweep stay under a few hundred MB.
inline constexpr size_t kMaxGrid = 1'000'000;

/// Parses a search space: a JSON object whose keys are option names of the
/// descriptor (`options`: its resolved options, for the valid names and
/// types), each value a list of values, {"min": a, "max": b, "step": c}
/// (a, a + c, ... up to b) or {"min": a, "max": b, "log": true, "count": n}
/// (n values evenly spaced in log from a to b). Integer options get integer
/// values. Dimensions come in key order (nlohmann sorts object keys). A
/// config error names `where` and the key: an unknown option (listing the
/// valid ones), a value of the wrong type, an empty list or range, a step
/// of zero or of the wrong sign, a count of zero, a log range that is not
/// positive, a range or a grid of more than kMaxGrid values (counted from
/// the range's description before any value is made, naming the count).
std::vector<SearchDimension> parseSearchSpace(const Json& space, const Json& options, const std::string& where);

/// A trial: its index in the full grid (stable across strategies, shards and
/// runs) and its option values.
struct Trial {
  size_t index = 0;
  Json params = Json::object();
};

/// Number of grid points (the product of the dimensions' sizes); a config
/// error naming the count above kMaxGrid.
size_t gridSize(const std::vector<SearchDimension>& dims);
/// Grid point `index`: the last dimension varies fastest.
Trial gridTrial(const std::vector<SearchDimension>& dims, size_t index);
/// Every grid point, in index order.
std::vector<Trial> gridTrials(const std::vector<SearchDimension>& dims);
/// `count` distinct grid points drawn with std::mt19937_64(seed) by a
/// partial Fisher-Yates shuffle (engine() % remaining; the same draw on
/// every standard library), in the order drawn; all of them when count is
/// at least the grid size.
std::vector<Trial> randomTrials(const std::vector<SearchDimension>& dims, size_t count, uint64_t seed);
/// The grid indices of randomTrials, without their params (8 bytes a trial).
std::vector<size_t> randomIndices(const std::vector<SearchDimension>& dims, size_t count, uint64_t seed);

/// `--shard i/N`: the i-th (1-based) of N disjoint slices.
struct Shard {
  size_t index = 1;
  size_t count = 1;
};
/// Parses "i/N" with 1 <= i <= N; a usage error naming the text otherwise.
Shard parseShard(const std::string& text);
/// The trials of a shard: those at positions p (in the list's order) with
/// p % N == i - 1, so the shards of one list are disjoint and cover it.
std::vector<Trial> shardOf(const std::vector<Trial>& trials, const Shard& shard);
std::vector<size_t> shardOf(const std::vector<size_t>& indices, const Shard& shard);
/// "i/N", as the log records it.
std::string shardText(const Shard& shard);

/// The metrics a trial is ranked by: retrieval `auc`, `r_at_100p`,
/// `recall_at_1`, `max_f1`; learning `f1`, `precision`, `recall`.
const std::vector<std::string>& tuneMetricNames();
/// Whether a metric is one of learning mode's.
bool isLearningMetric(const std::string& metric);
/// Every metric of a run (retrieval ones null when retrieval did not run).
Json trialMetrics(const DescriptorResult& run, bool retrieval);

/// trials.jsonl: the first line is the sweep (what the trials belong to:
/// base configuration, dataset, space, metric, mode, strategy) and the shard
/// of it the folder runs, {"shard": "i/N", "sweep": {...}}; every other line
/// one finished trial {"trial", "params", "metrics", "seconds"}.
struct TrialLog {
  Json sweep;                          // the sweep object of the first line
  std::vector<SearchDimension> dims;   // the sweep's space, as parseSearchSpace gave it
  std::string shard;                   // "i/N"; "" in logs written before shards were recorded
  std::vector<Json> trials;            // in file order, each checked against the sweep
  bool dropped_partial = false;        // the last line was cut short (a kill mid-write) and is not counted
  size_t valid_bytes = 0;              // length of the complete lines
};
/// Reads and checks a trial log: the one reader of `tune` resume, `tune
/// merge`, `table` and `report`. Read through readTextFile (a pipe, a
/// device or a folder is refused before any read) and every line through
/// parseJson (depth and duplicate-key limits). An input error names the
/// file, the line and the field: a missing or empty file, a line that is not
/// a JSON object, a sweep without its fields or with one of the wrong type,
/// a trial whose number is outside the grid, whose params are not that grid
/// point (other keys, other values), whose metrics are not numbers or null,
/// a trial given twice. Only a cut-short last line (a kill mid-write) is
/// dropped rather than refused.
TrialLog readTrialLog(const std::filesystem::path& path);
/// One line of the log (no newline): the trial, its metrics and seconds.
std::string trialLine(const Trial& trial, const Json& metrics, double seconds);

}  // namespace ratvision::eval
