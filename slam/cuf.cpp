// STUB, replaced in issue 9.
#include "slam/cuf.h"

#include <stdexcept>

namespace ratvision::slam {

CausalUpdateFilter::CausalUpdateFilter(const CufOptions& options) : options_(options) {}
void CausalUpdateFilter::step(const FrameInput&) { throw std::logic_error("CausalUpdateFilter: not built yet"); }
Pose2 CausalUpdateFilter::pose() const { return {}; }
double CausalUpdateFilter::distance(const Pose2&, const Pose2&) const { return 0.0; }
cv::Mat1b CausalUpdateFilter::image() const { return {}; }
Json CausalUpdateFilter::resolvedOptions() const { return optionsToJson(options_); }

}  // namespace ratvision::slam
