#pragma once

// Learning mode: the template store driven as RatSLAM's local view cells.

#include <vector>

#include "matching/template_store.h"

namespace ratvision::matching {

/// One frame: the best template (mean-gated, as OpenRatSLAM) matches when
/// its error is <= threshold; otherwise the frame becomes a new template.
LearningEvent observe(TemplateStore& store, const descriptors::DenseDescriptor& d, double threshold,
                      uint32_t frame);

/// Activation of every template for a query: threshold - error for errors
/// <= threshold, 0 otherwise (Kyprou 2009, eq. 3.17).
std::vector<double> activations(const TemplateStore& store, const PreparedQuery& q, double threshold);

}  // namespace ratvision::matching
