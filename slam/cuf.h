#pragma once

// The Causal Update filter ("The Causal Update Filter - A Novel Biologically
// Inspired Filter Paradigm for Appearance-Based SLAM", TU Chemnitz): the
// belief is a weighted mixture of Gaussians over (x, y, theta); a prior and
// an evidence Gaussian in consent are fused by the Bayesian product with the
// sum of their weights, the others are kept side by side with theirs (the
// additive update of RatSLAM's pose cells). A hypothesis without support
// fades because the rescaling after each vote for another shrinks it.
//
// Choices where the paper is silent (section IV, Algorithm IV.1). It gives
// no parameter values: the defaults below are ours.
// - Prediction moves every Gaussian by the unicycle model (theta first, then
//   x, y along the new heading) and adds process noise: variances per metre
//   and per radian of motion, and per second (the paper gives no values).
// - A template learnt at a frame remembers the estimate (the heaviest
//   Gaussian's mean and covariance) after that frame's prediction and brings
//   no evidence at that frame (as OpenRatSLAM links a new view cell without
//   injecting energy). A known template brings one evidence Gaussian: its
//   remembered mean, covariance remembered + evidence_sigma_*^2, and weight
//   evidence_weight (the paper's alpha of equation (9), relative to the
//   prior's total weight 1). A recognised id the filter never saw learnt is
//   learnt at that frame instead. Frames without evidence run no update.
// - Order: Algorithm IV.1 as printed. Priors in mixture order, evidences in
//   their order; each consenting pair gives a posterior fused from the
//   original prior and evidence (a prior in consent with two evidences
//   counts in both). INCORPORATE fuses the new Gaussian with the existing
//   posterior of the smallest consent below the threshold (ties: the
//   earlier one); the product takes that posterior's place and is checked
//   against the others again until it consents with none, so no two
//   posteriors are in consent.
// - Consent is "d < consent_threshold" (strict). RESCALE_AND_PRUNE divides
//   the weights by their sum, drops those below min_weight (the heaviest is
//   always kept), keeps the max_hypotheses heaviest and divides again. The
//   mixture is then sorted by weight, heaviest first, ties in their order
//   of incorporation (stable), so mixture().front() is the estimate.
// - Angles: theta differences are wrapped to (-pi, pi] in consent and
//   fusion, and every mean's theta is kept in (-pi, pi].

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "slam/backend.h"

namespace ratvision::slam {

struct CufOptions {
  double consent_threshold = 3.0;     // consent d (Mahalanobis-like, equation (10)) below which two Gaussians fuse
  double evidence_weight = 0.1;       // weight of a recognised template's evidence Gaussian (alpha)
  double min_weight = 0.01;           // posteriors below this weight after rescaling are pruned
  int max_hypotheses = 10;            // at most this many Gaussians survive an update (the heaviest)
  double evidence_sigma_xy = 2.0;     // evidence: its square is added to a remembered pose's x and y variances, metres
  double evidence_sigma_theta = 0.3;  // evidence: its square is added to the theta variance, radians
  double initial_sigma_xy = 0.1;      // the initial Gaussian at (0, 0, 0): x and y standard deviation, metres
  double initial_sigma_theta = 0.01;  // its theta standard deviation, radians
  double sigma_trans_per_m = 0.1;     // std dev of the travelled distance over 1 m of travel (variance per metre), m
  double sigma_rot_per_rad = 0.1;     // std dev of the turn over 1 rad of turning (variance per radian), rad
  double sigma_rot_per_m = 0.01;      // std dev of the heading drift over 1 m of travel (variance per metre), rad
  double sigma_xy_per_s = 0.01;       // x and y diffusion over 1 s, also when standing still (variance per second), m
  double sigma_theta_per_s = 0.001;   // theta diffusion over 1 s (variance per second), rad
  double distance_unit_xy = 1.0;      // distance(): metres per unit (OpenRatSLAM's pc_cell_x_size)
  double distance_unit_theta = 0.17453292519943295;  // distance(): radians per unit (2 pi / pc_dim_th 36)
  int image_size = 64;                // image(): width and height, pixels

  template <class V>
  void visit(V& v) {
    v("consent_threshold", consent_threshold, "consent below which Gaussians fuse");
    v("evidence_weight", evidence_weight, "weight of a recognised template's evidence");
    v("min_weight", min_weight, "posteriors lighter than this are pruned");
    v("max_hypotheses", max_hypotheses, "cap on the mixture's size");
    v("evidence_sigma_xy", evidence_sigma_xy, "metres");
    v("evidence_sigma_theta", evidence_sigma_theta, "radians");
    v("initial_sigma_xy", initial_sigma_xy, "metres");
    v("initial_sigma_theta", initial_sigma_theta, "radians");
    v("sigma_trans_per_m", sigma_trans_per_m, "metres over 1 m");
    v("sigma_rot_per_rad", sigma_rot_per_rad, "radians over 1 rad");
    v("sigma_rot_per_m", sigma_rot_per_m, "radians over 1 m");
    v("sigma_xy_per_s", sigma_xy_per_s, "metres over 1 s");
    v("sigma_theta_per_s", sigma_theta_per_s, "radians over 1 s");
    v("distance_unit_xy", distance_unit_xy, "metres per distance unit");
    v("distance_unit_theta", distance_unit_theta, "radians per distance unit");
    v("image_size", image_size, "pixels");
  }
  void check(const std::string& where) const;
};

/// One weighted Gaussian over (x, y, theta): metres, metres, radians.
struct CufGaussian {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
  double weight = 1.0;
};
using CufMixture = std::vector<CufGaussian>;

class CausalUpdateFilter final : public Backend {
 public:
  /// Starts with one Gaussian at (0, 0, 0) with the initial sigmas.
  explicit CausalUpdateFilter(const CufOptions& options);
  std::string name() const override { return "cuf"; }
  /// predict(in.odo, in.dt), then the template (see the header comment).
  /// Throws an input error for a non-finite odometry or a negative dt.
  void step(const FrameInput& in) override;
  /// The heaviest Gaussian's mean.
  Pose2 pose() const override;
  /// sqrt((dx / u_xy)^2 + (dy / u_xy)^2 + (wrap(dtheta) / u_theta)^2) with
  /// u_xy = distance_unit_xy and u_theta = distance_unit_theta: with the
  /// defaults, one unit is one OpenRatSLAM pose cell (1 m, 10 degrees).
  double distance(const Pose2& a, const Pose2& b) const override;
  /// The mixture's x-y density (theta marginalised) at the pixel centres of
  /// imageExtent(), x across, y down, scaled so that its maximum is 255.
  cv::Mat1b image() const override;
  Json resolvedOptions() const override { return optionsToJson(options_); }

  /// image()'s extent in metres: the square of side image_size * cell whose
  /// top-left corner is (x0, y0); pixel (c, r) is centred at
  /// (x0 + (c + 0.5) cell, y0 + (r + 0.5) cell). It covers every mean
  /// +- 3 standard deviations in x and y, is centred on that box, and its
  /// side is at least 1 m.
  struct ImageExtent {
    double x0 = 0.0;
    double y0 = 0.0;
    double cell = 0.0;
  };
  ImageExtent imageExtent() const;

  // The lower-level filter, for tests and direct use.

  /// The belief, heaviest first.
  const CufMixture& mixture() const { return mixture_; }
  size_t hypotheses() const { return mixture_.size(); }
  /// Replaces the belief (weights as given; not rescaled). Throws a config
  /// error for an empty mixture.
  void setMixture(CufMixture mixture);
  /// Moves every Gaussian by the odometry over dt seconds and adds process noise.
  void predict(const odometry::OdometryStep& odo, double dt);
  /// Algorithm IV.1 with this evidence (weights as given), then rescale,
  /// prune, cap and sort.
  void update(const CufMixture& evidence);
  /// The pose remembered for a template, or nullptr.
  const CufGaussian* templatePose(uint32_t template_id) const;

  /// The consent d of equation (10), theta difference wrapped; infinite when
  /// cov a + cov b is not positive definite.
  static double consent(const CufGaussian& a, const CufGaussian& b);
  /// The Bayesian product of a and b (normalised), weight a + b, theta wrapped.
  static CufGaussian fuse(const CufGaussian& a, const CufGaussian& b);

 private:
  void incorporate(CufGaussian g);
  void rescalePruneSort();

  CufOptions options_;
  CufMixture mixture_;
  CufMixture posteriors_;  // scratch for update(), kept to reuse its memory
  CufMixture evidence_;    // step()'s one evidence Gaussian
  std::vector<uint8_t> evidence_used_;
  Eigen::Matrix3d evidence_cov_;
  std::unordered_map<uint32_t, CufGaussian> templates_;
};

}  // namespace ratvision::slam
