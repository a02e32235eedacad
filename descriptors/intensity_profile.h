#pragma once

#include <string>

#include "descriptors/profile.h"

namespace ratvision::descriptors {

/// RatSLAM intensity templates: block means of grey / 255 over the crop.
/// With template_y_size > 1 this is the OpenRatSLAM visual template (Ball
/// et al. 2013); with template_y_size 1 it is the 1-D column profile of
/// Milford et al. (2004) and Kyprou (2009).
using IntensityProfileOptions = ProfileOptions;

class IntensityProfile : public Descriptor {
 public:
  explicit IntensityProfile(const IntensityProfileOptions& options) : options_(options) {}
  std::string name() const override { return "intensity_profile"; }
  Json options() const override { return optionsToJson(options_); }
  void checkImageSize(cv::Size size) const override { options_.cropBox(size, name()); }
  DescriptorValue compute(const cv::Mat& image) const override { return computeDense(image); }
  Comparison comparison() const override { return options_.comparison(); }
  double matchThreshold() const override { return options_.vt_match_threshold; }
  std::vector<std::string> matchingKeys() const override { return ProfileOptions::matchingKeys(); }
  std::string thresholdKey() const override { return "vt_match_threshold"; }
  std::vector<Stage> stages(const cv::Mat& image) const override;

  DenseDescriptor computeDense(const cv::Mat& image) const;

 private:
  IntensityProfileOptions options_;
};

}  // namespace ratvision::descriptors
