#pragma once

// CSV result files; the formats are in docs/metrics.md. Numbers are written in
// the shortest form that reads back to the same double ("inf" for infinity).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "eval/metrics.h"
#include "matching/match.h"
#include "odometry/odometry.h"
#include "slam/experience_map.h"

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
/// `n,recall,precision,chance_recall,chance_precision`: recall@N and
/// precision@N for N = 1..kMaxRankN and a random ranking's; a value that was
/// not computed (N above the matches kept) is empty.
void writeRecallAtNCsv(const RetrievalMetrics& m, const std::filesystem::path& path);
/// `frame,template,status,error`: status `new` or `matched`; error `inf` when
/// the store was empty.
void writeTemplatesCsv(const std::vector<matching::LearningEvent>& events,
                       const std::filesystem::path& path);

/// One frame of RatSLAM's back-end input: the recognised template (or
/// matching::kBlankTemplate) and the odometry since the previous frame.
struct ReplayRow {
  uint32_t frame = 0;
  uint32_t template_id = matching::kBlankTemplate;
  odometry::OdometryStep odo;
};

/// `frame,template,vtrans,vrot`: template `blank` for no view; vtrans in
/// m/s, vrot in rad/s.
void writeReplayCsv(const std::vector<ReplayRow>& rows, const std::filesystem::path& path);

/// `id,frame,template,x,y,theta`: the experiences' final map positions
/// (metres, radians) and the frame and template that made them.
void writeExperiencesCsv(const std::vector<slam::Experience>& experiences, const std::filesystem::path& path);
/// `from,to,frame,d,heading,facing,loop_closure`: loop_closure 0 or 1.
void writeLinksCsv(const std::vector<slam::Link>& links, const std::filesystem::path& path);

/// Readers of the files above; throw an input error naming file and line.
std::vector<MatchRow> readMatchesCsv(const std::filesystem::path& path);
std::vector<PrPoint> readPrCsv(const std::filesystem::path& path);
std::vector<matching::LearningEvent> readTemplatesCsv(const std::filesystem::path& path);
/// Also checks that frames are 0, 1, 2, ... in order, that odometry is
/// finite, and that a template id is at most one above the largest before
/// it (a new template takes the next id); the first template is 0.
std::vector<ReplayRow> readReplayCsv(const std::filesystem::path& path);

}  // namespace ratvision::eval
