#pragma once

// Learning mode: a store driven as RatSLAM's local view cells.

#include <vector>

#include "descriptors/descriptor.h"
#include "matching/store.h"
#include "matching/template_store.h"

namespace ratvision::matching {

/// RatSLAM local view cells over a store: each frame matches the best
/// template when its error is <= threshold, otherwise it becomes a new one.
///
/// With an expectation window w (Prasser et al. 2004), only templates within
/// w ids of the previous frame's best b can match; b is the unsuppressed
/// best when its error is <= threshold (else the frame's own template), so a
/// jump to a far template takes two frames. A blank frame (no visual input) goes to the
/// reserved kBlankTemplate and leaves the expectation alone.
class LocalViewCells {
 public:
  LocalViewCells(Store& store, double threshold, descriptors::LearningRules rules = {});
  LearningEvent observe(const descriptors::DescriptorValue& value, uint32_t frame, bool blank = false);

 private:
  Store& store_;
  double threshold_;
  descriptors::LearningRules rules_;
  int64_t previous_best_ = -1;
};

/// Activation of every template for a query: threshold - error for errors
/// <= threshold, 0 otherwise (Kyprou 2009, eq. 3.17).
std::vector<double> activations(const TemplateStore& store, const PreparedQuery& q, double threshold);

/// Activation 1 / (error + epsilon) for errors <= d_max, 0 otherwise,
/// normalised to sum to one over the active templates (Prasser et al. 2004).
std::vector<double> inverseActivations(const std::vector<Match>& errors, size_t num_templates,
                                       double d_max, double epsilon);

}  // namespace ratvision::matching
