#pragma once

#include <filesystem>
#include <string>

#include "common/options.h"
#include "eval/benchmark.h"

namespace ratvision::eval {

/// The printed comparison table: descriptor, AUC, R@100P, R@1, R@5, learning
/// TP/FP/FN, templates, ms per frame (describe + learning-mode matching).
std::string formatTable(const BenchmarkResult& result);

/// results.json for a benchmark: `context` (dataset, configuration, command
/// line, software versions) merged with the runs and their metrics.
Json resultsJson(const BenchmarkResult& result, const Json& context);

/// Writes the run folder: per descriptor run a subfolder with matches.csv,
/// pr.csv, templates.csv, templates.png, distance.png; at the top pr.png
/// (all curves), templates.png and distance.png (of the first run that ran)
/// and results.json, last, into `dir` (the temporary folder of a
/// common::OutputFolder, which moves it into place).
void writeRunFolder(const BenchmarkResult& result, const Json& context, const std::filesystem::path& dir);

}  // namespace ratvision::eval
