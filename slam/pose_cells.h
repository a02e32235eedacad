#pragma once

// STUB, replaced by the pose cell network (issue 9).

#include "slam/backend.h"

namespace ratvision::slam {

struct PoseCellOptions {
  template <class V>
  void visit(V&) {}
  void check(const std::string&) const {}
};

class PoseCellNetwork final : public Backend {
 public:
  explicit PoseCellNetwork(const PoseCellOptions& options);
  std::string name() const override { return "posecells"; }
  void step(const FrameInput& in) override;
  Pose2 pose() const override;
  double distance(const Pose2& a, const Pose2& b) const override;
  cv::Mat1b image() const override;
  Json resolvedOptions() const override;

 private:
  PoseCellOptions options_;
};

}  // namespace ratvision::slam
