#pragma once

#include <cstdint>
#include <vector>

namespace ratvision::matching {

/// One comparison result: stored entry `id` is at distance `error` from the
/// query, best at column shift `shift` (stored column = query column + shift).
struct Match {
  uint32_t id = 0;
  double error = 0.0;
  int shift = 0;
};

/// The ranked matches of one query in retrieval mode.
struct QueryMatches {
  uint32_t query = 0;      // query index (query traversal or frame)
  uint32_t ref_end = 0;    // refs [0, ref_end) were eligible
  std::vector<Match> best; // ascending error, at most K; ids are ref indices
};

/// The reserved "no visual input" template (Prasser et al. 2004).
inline constexpr uint32_t kBlankTemplate = 0xffffffffu;

/// What learning mode (RatSLAM local view cells) decided for one frame.
struct LearningEvent {
  uint32_t frame = 0;
  uint32_t template_id = 0;  // the matched or the newly created template, or kBlankTemplate
  bool is_new = false;
  double error = 0.0;        // best error against the store (infinity if empty or blank)
  bool blank() const { return template_id == kBlankTemplate; }
};

}  // namespace ratvision::matching
