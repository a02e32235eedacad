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
/// and results.json. Everything is written into a temporary sibling folder
/// that is renamed to `out` at the end, so `out` is either absent or
/// complete. `out` must not exist, or be empty, or `force` replaces it.
void writeRunFolder(const BenchmarkResult& result, const Json& context,
                    const std::filesystem::path& out, bool force);

}  // namespace ratvision::eval
