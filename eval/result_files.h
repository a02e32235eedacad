#pragma once

// CSV result files; the formats are in docs/metrics.md. Numbers are written in
// the shortest form that reads back to the same double ("inf" for infinity).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "eval/metrics.h"
#include "matching/match.h"

namespace ratvision::eval {

/// One row of matches.csv.
struct MatchRow {
  uint32_t query = 0;
  uint32_t rank = 0;  // 1-based
  uint32_t ref = 0;
  double distance = 0.0;
};

/// Shortest text that parses back to `value` ("inf", "-inf", "nan" for the
/// non-finite values).
std::string formatNumber(double value);

/// `query,rank,ref,distance`: every kept match of every query, rank 1-based.
void writeMatchesCsv(const std::vector<matching::QueryMatches>& matches,
                     const std::filesystem::path& path);
/// `threshold,precision,recall`: one row per curve point.
void writePrCsv(const std::vector<PrPoint>& curve, const std::filesystem::path& path);
/// `frame,template,status,error`: status `new` or `matched`; error `inf` when
/// the store was empty.
void writeTemplatesCsv(const std::vector<matching::LearningEvent>& events,
                       const std::filesystem::path& path);

/// Readers of the files above; throw an input error naming file and line.
std::vector<MatchRow> readMatchesCsv(const std::filesystem::path& path);
std::vector<PrPoint> readPrCsv(const std::filesystem::path& path);
std::vector<matching::LearningEvent> readTemplatesCsv(const std::filesystem::path& path);

}  // namespace ratvision::eval
