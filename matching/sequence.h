#pragma once

// Sequence matching, the SeqSLAM family: a query is matched by the best
// short straight trajectory through the difference matrix (references x
// queries) around it, after local contrast enhancement along the reference
// axis. Two searches:
//  - "openseqslam": OpenSeqSLAM (Suenderhauf 2013, doFindMatches.m):
//    ds + 1 columns, integer moves vmin*ds .. vmax*ds, reference offsets
//    floor(k * move / ds), a trajectory that leaves the data scores inf;
//    the match is the trajectory's start + ds/2.
//  - "traj", "cone", "hybrid": OpenSeqSLAM2.0 (Talbot et al. 2018,
//    SeqSLAMInstance.m): ds columns, offsets round(q * v) for the distinct
//    velocities in [vmin, vmax], trajectories inside the data only.
// Each query's score is its best sum over the best sum outside
// +-uniqueness_window/2 references (lower is more distinct), after the
// enhanced matrix is shifted so that its minimum is 0. docs/sequence.md
// lists every rule with its source line and what RatVision does where the
// references are odd.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "matching/match.h"

namespace ratvision::matching {

struct SequenceOptions {
  std::string method = "openseqslam";  // openseqslam, traj, cone or hybrid
  int ds = 10;                         // sequence length, frames (openseqslam: even, ds + 1 columns searched)
  double vmin = 0.8;                   // slowest trajectory, reference frames per query frame
  double vmax = 1.2;                   // fastest trajectory
  double v_step = 0.1;                 // traj: velocities vmin, vmin + v_step, ... snapped to distinct trajectories
  int contrast_window = 10;            // R: enhancement over +-R/2 references (even; 0: none)
  int uniqueness_window = 10;          // references within +-window/2 of the best are not its rival (even)
  double threshold = 0.9;              // a match is claimed when its score is below (OpenSeqSLAM's demo; OpenSeqSLAM2.0's u > 1.111)

  template <class V>
  void visit(V& v) {
    v("method", method, "search: openseqslam (OpenSeqSLAM), traj, cone or hybrid (OpenSeqSLAM2.0)");
    v("ds", ds, "sequence length in frames");
    v("vmin", vmin, "slowest trajectory, reference frames per query frame");
    v("vmax", vmax, "fastest trajectory, reference frames per query frame");
    v("v_step", v_step, "traj: velocity step before snapping to distinct trajectories");
    v("contrast_window", contrast_window, "contrast enhancement window R, references (even; 0 = none)");
    v("uniqueness_window", uniqueness_window, "window around the best excluded from the rival, references (even)");
    v("threshold", threshold, "score below which a match is claimed, [0, 1]");
  }
  void check(const std::string& where) const;
};

/// Which cells of the difference matrix exist: two traversals (every
/// reference for every query), or one sequence, where query frame j sees
/// frames [0, j - min_gap) only (the RatSLAM setting; a trajectory then uses
/// no frame after its query, so the search runs online).
struct SequencePosing {
  size_t refs = 0;
  size_t queries = 0;
  bool one_sequence = false;
  size_t min_gap = 0;
  /// References of query column j: refs, or max(0, j - min_gap).
  size_t rowsOf(size_t j) const;
};

/// One query's result: its ranked references (ascending error, ids are
/// references, error = the reference's sum over the rival's, both shifted)
/// and the best trajectory (a reference per query column from
/// first_column), empty when the query has no sequence around it.
struct SequenceMatch {
  QueryMatches matches;
  size_t first_column = 0;
  std::vector<int64_t> trajectory;
};

/// The search's velocities and the offsets of one trajectory: column k of
/// the trajectory is query column q + columns[k], its reference r + rows[k]
/// for the trajectory anchored at reference r.
struct SequenceTrajectory {
  double v = 0.0;
  std::vector<int> rows;
};
struct SequenceShape {
  std::vector<int> columns;
  std::vector<SequenceTrajectory> trajectories;
};
SequenceShape sequenceShape(const SequenceOptions& options, bool one_sequence);

/// One column's contrast enhancement as the stage applies it (window R,
/// even; 0: none).
std::vector<double> enhancedColumn(const std::vector<double>& distances, int contrast_window);

/// The whole stage over a difference matrix given column by column: call
/// addColumn for query columns 0, 1, ... in order with the distances of that
/// query to references [0, posing.rowsOf(j)), then finish(). Memory is one
/// window of enhanced columns, O(refs x ds), never the whole matrix.
class SequenceMatcher {
 public:
  /// k: references kept per query; `where` names the options in errors.
  SequenceMatcher(const SequenceOptions& options, const SequencePosing& posing, size_t k,
                  const std::string& where = "sequence");
  void addColumn(const std::vector<double>& distances);
  /// Every query's result, in query order.
  std::vector<SequenceMatch> finish();

 private:
  void search(size_t q);
  const double* column(size_t j) const;  // the enhanced column j, padded with +inf

  SequenceOptions options_;
  SequencePosing posing_;
  size_t k_;
  SequenceShape shape_;
  int pad_ = 0;
  size_t span_ = 0;                     // columns a query's trajectories cover
  size_t stride_ = 0;                   // doubles per stored column (refs + 2 pad)
  std::vector<double> ring_;            // the last span_ enhanced columns
  std::vector<int64_t> best_raw_ring_;  // hybrid, cone: each column's best reference by raw distance
  size_t next_column_ = 0;
  double min_ = 0.0;                    // minimum enhanced value so far
  bool any_ = false;
  struct Raw {                          // a query's ranking before the shift is known
    std::vector<Match> ranked;          // errors are raw sums
    double rival = 0.0;
    bool has_rival = false;
    double shift_min = 0.0;             // one sequence: the minimum when the query was searched
  };
  std::vector<Raw> raw_;
  std::vector<double> score_, acc_;     // search()'s scratch: per anchor, the best and the current sum
  std::vector<uint32_t> best_traj_;     // per anchor, its best trajectory
  std::vector<SequenceMatch> out_;
};

}  // namespace ratvision::matching
