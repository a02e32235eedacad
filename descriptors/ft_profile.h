#pragma once

// Frequency-tuned (FT) saliency profiles: the RatSLAM template of Yu et al.
// (Front. Neurorobot. 2020), i.e. the column profile of the saliency map of
// Achanta et al. (CVPR 2009) instead of the grey image. See docs/descriptors-ft.md.

#include <string>

#include <opencv2/core.hpp>

#include "descriptors/profile.h"

namespace ratvision::descriptors {

/// Profile grid options (flat JSON keys, as the intensity profile) plus the
/// saliency options.
struct FtProfileOptions {
  ProfileOptions profile;
  std::string saliency_band = "mean";  // "mean": |mean Lab - G_hc * Lab| (Achanta); "dog": |G_sigma_1 * Lab - G_sigma_2 * Lab|
  std::string smooth_space = "lab";    // where the Gaussians act: "lab" (Achanta's code, one conversion) or "rgb" (Yu's step order)
  double dog_sigma_1 = 1.0;            // "dog": high-cut (w_hc) Gaussian sigma, pixels of the input image
  double dog_sigma_2 = 8.0;            // "dog": low-cut (w_lc) Gaussian sigma, pixels of the input image; > dog_sigma_1
  double saliency_scale = 1.0;         // saliency map resolution relative to the crop, (0, 1]
  int saliency_max_width = 0;          // and at most this wide (aspect kept), pixels; 0 = no limit
  std::string saliency_normalisation = "lab";  // cell scaling: "lab" (S / saliency_lab_scale, clipped to 1) or "max" (S / map maximum)
  double saliency_lab_scale = 100.0;   // "lab": saliency (Lab units, Delta E 1976) that maps to cell value 1

  template <class V>
  void visit(V& v) {
    profile.visit(v);
    v("saliency_band", saliency_band, "\"mean\" (Achanta) or \"dog\" (difference of Gaussians)");
    v("smooth_space", smooth_space, "\"lab\" or \"rgb\": space the Gaussians smooth in");
    v("dog_sigma_1", dog_sigma_1, "high-cut Gaussian sigma, input pixels");
    v("dog_sigma_2", dog_sigma_2, "low-cut Gaussian sigma, input pixels");
    v("saliency_scale", saliency_scale, "saliency resolution relative to the crop, (0, 1]");
    v("saliency_max_width", saliency_max_width, "saliency map width limit, pixels; 0 = none");
    v("saliency_normalisation", saliency_normalisation, "\"lab\" (fixed scale) or \"max\" (map maximum)");
    v("saliency_lab_scale", saliency_lab_scale, "Lab units that map to cell value 1");
  }
  void check(const std::string& where) const;
  /// The size of the saliency map for a crop of this size (the crop scaled
  /// by saliency_scale, then down to saliency_max_width); throws a config
  /// error when it cannot hold the grid.
  cv::Size mapSize(cv::Size crop, const std::string& where) const;
};

/// CIE L*a*b* of an 8-bit grey (R = G = B) or BGR image, float, as OpenCV's
/// COLOR_BGR2Lab on CV_32FC3 in [0, 1]: sRGB gamma linearised, D65 white,
/// L in [0, 100], a and b roughly [-108, 98].
cv::Mat3f labImage(const cv::Mat& image);

/// The mean Lab vector of an image.
cv::Vec3d meanLab(const cv::Mat3f& lab);

/// Per pixel Euclidean distance |lab(y, x) - ref| (Delta E 1976).
cv::Mat1f labDistance(const cv::Mat3f& lab, const cv::Vec3d& ref);

/// Per pixel Euclidean distance |a(y, x) - b(y, x)|.
cv::Mat1f labDistance(const cv::Mat3f& a, const cv::Mat3f& b);

/// The FT saliency map of a whole 8-bit grey or BGR image (already cropped),
/// at mapSize(image.size()), in Lab units. Throws an input error for other
/// image types.
cv::Mat1f ftSaliency(const cv::Mat& image, const FtProfileOptions& options,
                     const std::string& where = "ft_profile");

class FtProfile : public Descriptor {
 public:
  explicit FtProfile(const FtProfileOptions& options) : options_(options) {}
  std::string name() const override { return "ft_profile"; }
  Json options() const override { return optionsToJson(options_); }
  void checkImageSize(cv::Size size) const override;
  DescriptorValue compute(const cv::Mat& image) const override { return computeDense(image); }
  Comparison comparison() const override { return options_.profile.comparison(); }
  double matchThreshold() const override { return options_.profile.vt_match_threshold; }
  std::vector<std::string> matchingKeys() const override { return ProfileOptions::matchingKeys(); }
  std::string thresholdKey() const override { return "vt_match_threshold"; }
  std::vector<Stage> stages(const cv::Mat& image) const override;

  DenseDescriptor computeDense(const cv::Mat& image) const;
  /// The saliency map of the crop box, in Lab units (see ftSaliency).
  cv::Mat1f saliencyMap(const cv::Mat& image) const;

 private:
  DenseDescriptor cells(const cv::Mat1f& map) const;
  FtProfileOptions options_;
};

}  // namespace ratvision::descriptors
