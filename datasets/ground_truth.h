#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/types.h"

namespace ratvision::datasets {

/// True (query, ref) pairs. For two traversals, query indexes the query
/// traversal and ref the reference traversal; for one sequence both index
/// the same sequence and ref < query.
///
/// Each pair is hard or soft (VPR_Tutorial's GThard / GTsoft): a hard pair
/// is a match that must be found; a soft-only pair is a match that may be
/// found and is neither rewarded nor punished (docs/metrics.md). A pair
/// added both ways is hard.
class GroundTruth {
 public:
  GroundTruth() = default;
  GroundTruth(size_t num_queries, size_t num_refs);

  void add(uint32_t query, uint32_t ref, bool hard = true);
  /// The true refs of a query, hard and soft, sorted ascending.
  const std::vector<uint32_t>& refsOf(uint32_t query) const { return refs_[query]; }
  /// The hard refs of a query, sorted ascending (a subset of refsOf).
  const std::vector<uint32_t>& hardRefsOf(uint32_t query) const { return hard_[query]; }
  /// Whether (query, ref) is a pair, hard or soft.
  bool contains(uint32_t query, uint32_t ref) const;
  bool isHard(uint32_t query, uint32_t ref) const;
  /// A pair that is soft and not hard: set aside by the metrics.
  bool isSoftOnly(uint32_t query, uint32_t ref) const { return contains(query, ref) && !isHard(query, ref); }
  /// Whether the query has a hard ref r with r < ref_end (reachable when only
  /// refs [0, ref_end) are eligible): only hard pairs count for recall.
  bool hasRefBefore(uint32_t query, uint32_t ref_end) const;
  size_t numQueries() const { return refs_.size(); }
  size_t numRefs() const { return num_refs_; }
  size_t numPairs() const;      // hard and soft
  size_t numHardPairs() const;
  /// Whether any pair is soft only.
  bool hasSoftPairs() const { return numPairs() != numHardPairs(); }

  /// The same pairs for the two traversals played as one sequence of
  /// num_refs + num_queries frames: (q, r) becomes (num_refs + q, r).
  GroundTruth asOneSequence() const;

  /// The pairs with query in [q_begin, q_end) and ref in [r_begin, r_end),
  /// renumbered from 0 in each range (for frameRange).
  GroundTruth restricted(size_t q_begin, size_t q_end, size_t r_begin, size_t r_end) const;

 private:
  std::vector<std::vector<uint32_t>> refs_;  // per query, every pair's ref
  std::vector<std::vector<uint32_t>> hard_;  // per query, the hard pairs' refs
  size_t num_refs_ = 0;
};

/// Reads a `query,ref[,hard]` CSV of 0-based indices for two traversals (a
/// header line is allowed). `hard` is 1 (a hard pair) or 0 (soft only);
/// without the column every pair is hard. Throws an input error naming file
/// and line for a non-number, a negative index, one beyond num_queries /
/// num_refs, a hard flag other than 0 or 1, or more than 3 columns.
GroundTruth loadMatchList(const std::filesystem::path& path, size_t num_queries, size_t num_refs);

/// Reads a `query,ref[,hard]` CSV for ONE sequence of num_frames frames, where
/// frame t is compared only with frames r < t - min_gap. As loadMatchList, and
/// also an input error naming file and line when ref >= query. A row within
/// the gap (r + min_gap >= t) is left out and counted in *ignored_within_gap;
/// when no row is left, an input error says that no pair is reachable.
GroundTruth loadRevisitList(const std::filesystem::path& path, size_t num_frames, size_t min_gap,
                            size_t* ignored_within_gap = nullptr);

/// Throws an input error "WHAT: no ground-truth pair is reachable with min
/// gap N" unless some pair (t, r) of gt has r < t - min_gap, e.g. for
/// revisitsFromPoses with a gap longer than the sequence or a tiny radius.
void requireReachablePairs(const GroundTruth& gt, size_t min_gap, const std::string& what);

/// Reads a `frame,x,y[,theta]` CSV (metres, radians; header allowed) with one
/// row per frame 0..num_frames-1. has_theta tells whether theta was given.
/// Input errors naming file and line: a frame given twice (both lines), theta
/// on some rows but not on others (the first row that differs), more than 4
/// columns.
std::vector<Pose2> loadPositions(const std::filesystem::path& path, size_t num_frames,
                                 bool* has_theta = nullptr);

/// Revisits of one sequence: (t, r) is a pair when r < t - min_gap, the two
/// positions are within radius metres and, when max_heading_diff >= 0, their
/// headings differ by at most max_heading_diff radians.
GroundTruth revisitsFromPoses(const std::vector<Pose2>& poses, double radius, size_t min_gap,
                              double max_heading_diff);

}  // namespace ratvision::datasets
