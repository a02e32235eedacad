// STUB, replaced in issue 9.
#include "slam/pose_cells.h"

#include <stdexcept>

namespace ratvision::slam {

PoseCellNetwork::PoseCellNetwork(const PoseCellOptions& options) : options_(options) {}
void PoseCellNetwork::step(const FrameInput&) { throw std::logic_error("PoseCellNetwork: not built yet"); }
Pose2 PoseCellNetwork::pose() const { return {}; }
double PoseCellNetwork::distance(const Pose2&, const Pose2&) const { return 0.0; }
cv::Mat1b PoseCellNetwork::image() const { return {}; }
Json PoseCellNetwork::resolvedOptions() const { return optionsToJson(options_); }

}  // namespace ratvision::slam
