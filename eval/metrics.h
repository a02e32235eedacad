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

/// Recall@N and precision@N are computed for N = 1..kMaxRankN.
inline constexpr size_t kMaxRankN = 25;

/// What a random ranking scores on the same queries and ground truth
/// (docs/metrics.md, "Chance"): recall@N exactly; the curve's numbers as the
/// mean of kChanceRounds random rankings drawn from a fixed seed.
struct RetrievalChance {
  double auc = 0.0;
  double r_at_100p = 0.0;
  double max_f1 = 0.0;
  double extended_precision = 0.0;
  double recall_at_1 = 0.0;
  double recall_at_5 = 0.0;
  double recall_at_10 = 0.0;
  std::vector<double> recall_at_n;     // N = 1..kMaxRankN
  std::vector<double> precision_at_n;  // N = 1..kMaxRankN
};
inline constexpr size_t kChanceRounds = 32;

struct RetrievalMetrics {
  size_t queries = 0;          // queries with at least one candidate left after soft-only refs are set aside
  size_t queries_with_gt = 0;  // queries with a reachable hard pair (the recall denominator)
  size_t soft_matches = 0;     // kept matches on soft-only pairs, set aside (neither true nor false)
  std::vector<PrPoint> curve;  // one point per distinct best distance, ascending
  double auc = 0.0;
  double r_at_100p = 0.0;
  double recall_at_1 = 0.0;    // NaN when fewer than N matches were kept per query (ranks < N)
  double recall_at_5 = 0.0;
  double recall_at_10 = 0.0;
  std::vector<double> recall_at_n;     // N = 1..kMaxRankN; NaN for N > ranks
  std::vector<double> precision_at_n;  // N = 1..kMaxRankN; NaN for N > ranks
  double extended_precision = 0.0;     // VPR-Bench's EP: (precision at the lowest recall + R@100P) / 2
  double max_f1 = 0.0;
  double threshold = 0.0;      // the configured threshold
  double precision_at_threshold = 0.0;  // 0 when nothing is predicted at the threshold
  double recall_at_threshold = 0.0;
  RetrievalChance chance;
};

/// Retrieval metrics of ranked matches against ground truth (query, ref).
/// A query's matches on soft-only pairs are set aside (removed from its
/// ranking, as VPR_Tutorial does); its best is its best remaining match, a
/// true positive only on a hard pair. `ranks` is the number of matches kept
/// per query besides soft-only ones (recall@N for N > ranks is NaN).
/// Throws an input error for a query or ref outside the ground truth, a query
/// listed twice, a NaN distance or a `best` list not in ascending distance;
/// a config error for a NaN threshold.
RetrievalMetrics evaluateRetrieval(const std::vector<matching::QueryMatches>& matches,
                                   const datasets::GroundTruth& gt, double threshold,
                                   size_t ranks = kMaxRankN);

/// Recall@K alone: fraction of queries with a reachable hard pair whose first
/// K matches, soft-only pairs set aside, contain a hard pair (0 when no query
/// has a reachable pair).
double recallAtK(const std::vector<matching::QueryMatches>& matches,
                 const datasets::GroundTruth& gt, size_t k);

/// The most soft-only refs of any query: a store asked for K plus this many
/// matches keeps K after the soft-only ones are set aside.
size_t maxSoftOnlyRefs(const datasets::GroundTruth& gt);

/// Area under a precision/recall curve (ascending threshold, so ascending
/// recall) by the trapezoid rule, starting at (recall 0, first precision).
double prAuc(const std::vector<PrPoint>& curve);

struct LearningMetrics {
  size_t expected = 0;  // frames with a reachable hard ground-truth pair
  size_t tp = 0;        // claims whose frame and the template's creating frame are a hard pair
  size_t fp = 0;        // claims on a pair that is not in the ground truth
  size_t fn = 0;
  size_t soft_claims = 0;       // claims on a soft-only pair: neither true nor false
  size_t reference_claims = 0;  // claims of reference-traversal frames (two traversals): not scored
  double precision = 0.0;  // 0 when there are no claims
  double recall = 0.0;     // 0 when nothing is expected
  double chance_precision = 0.0;  // the same claims, each on a template of a random eligible frame
  double chance_recall = 0.0;
  size_t templates = 0;
};

/// How a learning-mode claim is scored.
enum class ClaimVerdict { kTrue, kFalse, kSoft, kReference };

/// One loop-closure claim of learning mode: a frame that matched a template
/// made more than min_gap frames earlier.
struct LoopClaim {
  uint32_t frame = 0;
  uint32_t template_id = 0;
  uint32_t template_frame = 0;  // the frame that made the template
  ClaimVerdict verdict = ClaimVerdict::kFalse;  // (frame, template_frame) against the ground truth
};

/// Loop-closure claims of learning mode against one-sequence ground truth
/// (query = later frame, ref = earlier frame) with minimum frame gap.
/// A claim is judged by what was compared: frame t's claim on template k is
/// true when (t, the frame that created k) is a hard pair, set aside when it
/// is a soft-only pair, false otherwise. Frames below reference_frames (the
/// reference traversal of two traversals played as one sequence) make
/// reference claims, counted apart and not scored.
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
                                 std::vector<LoopClaim>* claims = nullptr, size_t reference_frames = 0);

}  // namespace ratvision::eval
