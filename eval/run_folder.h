#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "common/options.h"
#include "eval/benchmark.h"
#include "eval/slam_run.h"

namespace ratvision::eval {

/// A run that scores fewer queries than this says so under its table.
inline constexpr size_t kFewQueries = 20;

/// The printed comparison table: descriptor, queries scored, AUC, R@100P,
/// R@1, R@5, learning TP/FP/FN, templates, ms per frame (describe +
/// learning-mode matching); then a chance row (a random ranking on the same
/// queries) and gapWarnings.
std::string formatTable(const BenchmarkResult& result);

/// Warning lines naming --min-gap: when the gap drops more than half of the
/// ground-truth rows, and for each run that scores fewer than kFewQueries
/// queries. Empty when neither holds.
std::string gapWarnings(const BenchmarkResult& result);

/// results.json for a benchmark: `context` (dataset, configuration, command
/// line, software versions) merged with the runs and their metrics.
Json resultsJson(const BenchmarkResult& result, const Json& context);

/// Writes the run folder: per descriptor run a subfolder with matches.csv,
/// pr.csv, recall_at_n.csv, templates.csv, templates.png, distance.png; at
/// the top pr.png and recall_at_n.png (all runs), templates.png and
/// distance.png (of the first run that ran)
/// and results.json, last, into `dir` (the temporary folder of a
/// common::OutputFolder, which moves it into place).
void writeRunFolder(const BenchmarkResult& result, const Json& context, const std::filesystem::path& dir);

/// A run's folder name: its label with anything but [A-Za-z0-9_.-] as '_',
/// suffixed _2, _3, ... when `used` already has it (then added to `used`).
std::string uniqueFolderName(const std::string& label, std::set<std::string>& used);
/// Creates one folder inside a run folder; an output error naming it.
void makeFolder(const std::filesystem::path& dir);
/// A finite number, or null.
Json jsonNumber(double v);
/// results.json's "bad_frames": [{"frame", "error"}, ...].
Json badFramesJson(const std::vector<BadFrame>& bad_frames);

/// The `slam` table: descriptor x back end, front-end and map loop-closure
/// precision and recall, experiences, ATE, ms per frame.
std::string formatSlamTable(const std::vector<SlamRun>& runs);

/// results.json for `slam`: `context` merged with a "runs" array, one entry
/// per descriptor x back end (docs/slam.md lists the fields).
Json slamResultsJson(const std::vector<SlamRun>& runs, const Json& context);

/// Writes the `slam` run folder: per run a subfolder with experiences.csv,
/// links.csv, poses.csv, loop_closures.csv, replay.csv, map.png and posecells.png; results.json
/// last. `truth` (ground-truth positions per frame) is drawn in map.png
/// after aligning it to each map, when given.
void writeSlamRunFolder(const std::vector<SlamRun>& runs, const Json& context, const std::vector<Pose2>* truth,
                        const std::filesystem::path& dir);

}  // namespace ratvision::eval
