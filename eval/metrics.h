#pragma once

// Loop-closure metrics; the definitions are in docs/metrics.md.

#include <cstddef>
#include <vector>

#include "datasets/ground_truth.h"
#include "matching/match.h"

namespace ratvision::eval {

struct PrPoint {
  double threshold = 0.0;
  double precision = 0.0;
  double recall = 0.0;
};

struct RetrievalMetrics {
  size_t queries = 0;          // queries with at least one candidate
  size_t queries_with_gt = 0;  // queries with a reachable true pair (the recall denominator)
  std::vector<PrPoint> curve;  // one point per distinct best distance, ascending
  double auc = 0.0;
  double r_at_100p = 0.0;
  double recall_at_1 = 0.0;
  double recall_at_5 = 0.0;
  double recall_at_10 = 0.0;
  double max_f1 = 0.0;
  double threshold = 0.0;      // the configured threshold
  double precision_at_threshold = 0.0;  // 0 when nothing is predicted at the threshold
  double recall_at_threshold = 0.0;
};

/// Retrieval metrics of ranked matches against ground truth (query, ref).
/// Throws an input error for a query or ref outside the ground truth, a query
/// listed twice, a NaN distance or a `best` list not in ascending distance;
/// a config error for a NaN threshold.
RetrievalMetrics evaluateRetrieval(const std::vector<matching::QueryMatches>& matches,
                                   const datasets::GroundTruth& gt, double threshold);

/// Recall@K alone: fraction of queries with a reachable true pair whose first
/// K matches contain one (0 when no query has a reachable pair).
double recallAtK(const std::vector<matching::QueryMatches>& matches,
                 const datasets::GroundTruth& gt, size_t k);

/// Area under a precision/recall curve (ascending threshold, so ascending
/// recall) by the trapezoid rule, starting at (recall 0, first precision).
double prAuc(const std::vector<PrPoint>& curve);

struct LearningMetrics {
  size_t expected = 0;  // frames with a reachable ground-truth pair
  size_t tp = 0;
  size_t fp = 0;
  size_t fn = 0;
  double precision = 0.0;  // 0 when there are no claims
  double recall = 0.0;     // 0 when nothing is expected
  size_t templates = 0;
};

/// One loop-closure claim of learning mode: a frame that matched a template
/// made more than min_gap frames earlier.
struct LoopClaim {
  uint32_t frame = 0;
  uint32_t template_id = 0;
  uint32_t template_frame = 0;  // the frame that made the template
  bool correct = false;         // an earlier ground-truth pair of the frame has the template
};

/// Loop-closure claims of learning mode against one-sequence ground truth
/// (query = later frame, ref = earlier frame) with minimum frame gap.
/// Events come in ascending frame order; a frame may be missing (skipped as
/// undecodable), and is then neither expected nor a claim. A blank frame
/// (kBlankTemplate, no visual input) is never a claim; when it has a
/// reachable pair it is expected, so it counts as a miss.
/// Throws an input error when frames do not ascend, a new
/// template reuses an id, a match names an unknown template, or the ground
/// truth has fewer than N frames.
/// When claims is given, every claim is appended to it in frame order.
LearningMetrics evaluateLearning(const std::vector<matching::LearningEvent>& events,
                                 const datasets::GroundTruth& gt, size_t min_gap,
                                 std::vector<LoopClaim>* claims = nullptr);

}  // namespace ratvision::eval
