#pragma once

// Gabor complex-cell grid (Prasser, Wyeth and Milford 2004): odd Gabor
// filters, winner-takes-most competition across orientations, and complex
// cells pooling each orientation layer on a square grid. docs/descriptors-gabor.md
// gives the readings of the damaged passages of the paper.

#include <numbers>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "descriptors/descriptor.h"

namespace ratvision::descriptors {

/// Options; defaults are the paper's Table I values where the paper gives
/// them (the carrier frequency is our reading, see the docs).
struct GaborGridOptions {
  int image_width = 64;   // input resized to this width, pixels
  int image_height = 48;  // input resized to this height, pixels
  double min_std = 0.01;  // floor of the input's grey std (grey / 255) in the normalisation
  int filter_size = 11;   // Gabor kernel side, pixels (odd)
  double sigma = 2.0;     // Gabor envelope standard deviation, pixels
  double frequency = 2.0 * std::numbers::pi / 8.0;  // carrier omega, rad/pixel
  int orientations = 2;          // edge orientations l * 180 / n degrees (0 = horizontal edges)
  int scales = 1;                // filter scales
  double scale_factor = 2.0;     // per scale: sigma and size times this, omega divided by it
  double gamma = 0.3;            // winner-takes-most competition parameter, in [0, 1)
  double delta = 0.7;            // complex cell sensitivity: threshold on r (units of the response)
  double receptive_field = 3.0;  // s: std of the complex cells' Gaussian receptive field, pixels
  int spacing = 6;               // complex cell grid spacing, pixels
  double d_max = 20.0;           // match threshold: SAD over all units
  double epsilon = 1.0;          // activation 1 / (d + epsilon), SAD units
  int expectation_window =
      4;  // temporal suppression: templates within this many ids of the last best
  double blank_threshold = 0.05;  // a frame whose largest unit is below this is blank

  template <class V>
  void visit(V& v) {
    v("image_width", image_width, "resized input width, pixels");
    v("image_height", image_height, "resized input height, pixels");
    v("min_std", min_std, "floor of the grey std in the normalisation, grey / 255");
    v("filter_size", filter_size, "Gabor kernel side, pixels, odd");
    v("sigma", sigma, "Gabor envelope std, pixels");
    v("frequency", frequency, "Gabor carrier frequency omega, rad/pixel");
    v("orientations", orientations, "edge orientations");
    v("scales", scales, "filter scales");
    v("scale_factor", scale_factor, "sigma and size factor per scale");
    v("gamma", gamma, "competition parameter, [0, 1)");
    v("delta", delta, "complex cell sensitivity");
    v("receptive_field", receptive_field, "complex cell receptive field s, pixels");
    v("spacing", spacing, "complex cell grid spacing, pixels");
    v("d_max", d_max, "match threshold, SAD over units");
    v("epsilon", epsilon, "activation 1 / (d + epsilon), SAD units");
    v("expectation_window", expectation_window, "temporal suppression window, template ids");
    v("blank_threshold", blank_threshold, "blank when every unit is below this");
  }
  void check(const std::string& where) const;

  /// Kernel side of scale k, pixels (odd): 2 round(half * factor^k) + 1.
  int kernelSize(int scale) const;
};

/// Where the complex cells sit: only where the largest kernel fits inside
/// the image (the valid region), floor(valid / spacing) cells per axis,
/// each centred in its spacing x spacing block, the blocks centred in the
/// valid region. 64x48, 11x11, spacing 6: 9 x 6 cells.
struct GridLayout {
  int margin = 0;   // valid region starts this many pixels in from each edge
  int rows = 0;     // cells per layer, vertically
  int cols = 0;     // cells per layer, horizontally
  double y0 = 0;    // centre of cell row 0, pixels (image coordinates)
  double x0 = 0;    // centre of cell column 0, pixels
  int spacing = 0;  // pixels between cell centres
  int layers = 0;   // orientation layers (scales x orientations)
};

/// The odd Gabor kernel sin(omega u) exp(-(x^2 + y^2) / (2 sigma^2)), u =
/// -x sin(theta) + y cos(theta) the coordinate across an edge at angle
/// theta (radians from horizontal), scaled to unit energy (sum of squares 1).
cv::Mat1f oddGaborKernel(int size, double sigma, double omega, double theta);

/// Winner-takes-most at one pixel: r = max(0, |q| - gamma M) / (1 - gamma),
/// M the largest |q| over orientations there.
double competition(double q, double m, double gamma);

class GaborGrid : public Descriptor {
 public:
  explicit GaborGrid(const GaborGridOptions& options);
  std::string name() const override { return "gabor_grid"; }
  Json options() const override { return optionsToJson(options_); }
  /// Any non-empty image fits: it is resized.
  void checkImageSize(cv::Size size) const override;
  DescriptorValue compute(const cv::Mat& image) const override { return computeDense(image); }
  Comparison comparison() const override;
  double matchThreshold() const override { return options_.d_max; }
  LearningRules learningRules() const override { return {options_.expectation_window}; }
  std::vector<std::string> matchingKeys() const override {
    return {"d_max", "epsilon", "expectation_window", "blank_threshold"};
  }
  std::string thresholdKey() const override { return "d_max"; }
  /// Blank when every unit is below blank_threshold.
  bool isBlank(const DescriptorValue& value) const override;
  std::vector<Stage> stages(const cv::Mat& image) const override;

  /// Units, layer by layer (scale-major, then orientation): rows = layers x
  /// grid rows, cols = grid cols; unit (l, i, j) at values[(l * rows + i) * cols + j].
  DenseDescriptor computeDense(const cv::Mat& image) const;
  const GridLayout& layout() const { return layout_; }
  /// The epsilon of the activation 1 / (d + epsilon) (matching::inverseActivations).
  double activationEpsilon() const { return options_.epsilon; }

  /// The resized grey image at zero mean and unit variance.
  cv::Mat1f normalisedInput(const cv::Mat& image) const;
  /// Filter responses after competition, one per layer, over the valid
  /// region (image size minus the margin on every side).
  std::vector<cv::Mat1f> competedResponses(const cv::Mat1f& input) const;
  /// Complex cells c = tanh(sum g H(r - delta) r) of the competed responses.
  DenseDescriptor pool(const std::vector<cv::Mat1f>& responses) const;

 private:
  GaborGridOptions options_;
  GridLayout layout_;
  std::vector<cv::Mat1f> kernels_;        // scale-major, then orientation
  int pool_radius_ = 0;                   // receptive field window half side, pixels
  std::vector<float> pool_wx_, pool_wy_;  // separable Gaussian g over the window
};

}  // namespace ratvision::descriptors
