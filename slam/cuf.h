#pragma once

// STUB, replaced by the Causal Update filter (issue 9).

#include "slam/backend.h"

namespace ratvision::slam {

struct CufOptions {
  template <class V>
  void visit(V&) {}
  void check(const std::string&) const {}
};

class CausalUpdateFilter final : public Backend {
 public:
  explicit CausalUpdateFilter(const CufOptions& options);
  std::string name() const override { return "cuf"; }
  void step(const FrameInput& in) override;
  Pose2 pose() const override;
  double distance(const Pose2& a, const Pose2& b) const override;
  cv::Mat1b image() const override;
  Json resolvedOptions() const override;

 private:
  CufOptions options_;
};

}  // namespace ratvision::slam
