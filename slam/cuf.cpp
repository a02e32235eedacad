#include "slam/cuf.h"

#include "slam/angles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace ratvision::slam {
namespace {

constexpr double kPi = std::numbers::pi;

// (0, hi]: a scale, a standard deviation or a weight that must not be zero.
void checkPositive(const std::string& where, const char* key, double value, double hi) {
  if (!(value > 0.0 && value <= hi)) {
    throwConfig(where + ": key '" + key + "' = " + detail::shortDump(Json(value)) + " must be positive and at most " +
                detail::shortDump(Json(hi)));
  }
}

// b - a with the theta difference wrapped.
Eigen::Vector3d difference(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Vector3d d = b - a;
  d.z() = wrapAngle(d.z());
  return d;
}

Eigen::Matrix3d symmetric(const Eigen::Matrix3d& m) { return 0.5 * (m + m.transpose()); }

}  // namespace

void CufOptions::check(const std::string& where) const {
  checkPositive(where, "consent_threshold", consent_threshold, 1e6);
  checkPositive(where, "evidence_weight", evidence_weight, 1e6);
  checkRange(where, "min_weight", min_weight, 0.0, 1.0);
  checkRange(where, "max_hypotheses", max_hypotheses, 1, 1000);
  checkPositive(where, "evidence_sigma_xy", evidence_sigma_xy, 1e6);
  checkPositive(where, "evidence_sigma_theta", evidence_sigma_theta, 1e3);
  checkPositive(where, "initial_sigma_xy", initial_sigma_xy, 1e6);
  checkPositive(where, "initial_sigma_theta", initial_sigma_theta, 1e3);
  checkRange(where, "sigma_trans_per_m", sigma_trans_per_m, 0.0, 1e3);
  checkRange(where, "sigma_rot_per_rad", sigma_rot_per_rad, 0.0, 1e3);
  checkRange(where, "sigma_rot_per_m", sigma_rot_per_m, 0.0, 1e3);
  checkRange(where, "sigma_xy_per_s", sigma_xy_per_s, 0.0, 1e3);
  checkRange(where, "sigma_theta_per_s", sigma_theta_per_s, 0.0, 1e3);
  checkPositive(where, "distance_unit_xy", distance_unit_xy, 1e6);
  checkPositive(where, "distance_unit_theta", distance_unit_theta, 1e3);
  checkRange(where, "image_size", image_size, 1, 4096);
}

CausalUpdateFilter::CausalUpdateFilter(const CufOptions& options) : options_(options) {
  options_.check("cuf");
  const double exy = options_.evidence_sigma_xy * options_.evidence_sigma_xy;
  const double eth = options_.evidence_sigma_theta * options_.evidence_sigma_theta;
  evidence_cov_ = Eigen::Vector3d(exy, exy, eth).asDiagonal();
  const double ixy = options_.initial_sigma_xy * options_.initial_sigma_xy;
  const double ith = options_.initial_sigma_theta * options_.initial_sigma_theta;
  CufGaussian start;
  start.cov = Eigen::Vector3d(ixy, ixy, ith).asDiagonal();
  mixture_.push_back(start);
  posteriors_.reserve(static_cast<size_t>(options_.max_hypotheses) + 2);
  evidence_.resize(1);
}

double CausalUpdateFilter::consent(const CufGaussian& a, const CufGaussian& b) {
  const Eigen::LLT<Eigen::Matrix3d> llt(a.cov + b.cov);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d = difference(a.mean, b.mean);
  const double q = d.dot(llt.solve(d));
  return std::isfinite(q) ? std::sqrt(std::max(q, 0.0)) : std::numeric_limits<double>::infinity();
}

CufGaussian CausalUpdateFilter::fuse(const CufGaussian& a, const CufGaussian& b) {
  CufGaussian out = a;
  out.weight = a.weight + b.weight;
  const Eigen::LLT<Eigen::Matrix3d> llt(a.cov + b.cov);
  if (llt.info() != Eigen::Success) return out;  // consent() calls such a pair infinitely far apart
  // Kalman form: K = A (A + B)^-1, mean a + K (b - a), covariance (I - K) A.
  const Eigen::Matrix3d gain = llt.solve(a.cov).transpose();
  out.mean = a.mean + gain * difference(a.mean, b.mean);
  out.mean.z() = wrapAngle(out.mean.z());
  out.cov = symmetric(a.cov - gain * a.cov);
  return out;
}

void CausalUpdateFilter::setMixture(CufMixture mixture) {
  if (mixture.empty()) throwConfig("cuf: setMixture: the mixture is empty");
  for (const auto& g : mixture) {
    if (!(g.weight > 0.0) || !std::isfinite(g.weight)) {
      throwConfig("cuf: setMixture: weight " + detail::shortDump(Json(g.weight)) + " is not a positive number");
    }
  }
  mixture_ = std::move(mixture);
  for (auto& g : mixture_) g.mean.z() = wrapAngle(g.mean.z());
}

void CausalUpdateFilter::predict(const odometry::OdometryStep& odo, double dt) {
  const double d = odo.vtrans * dt;
  const double turn = odo.vrot * dt;
  const double ad = std::abs(d);
  const Eigen::Vector2d motion_var(options_.sigma_trans_per_m * options_.sigma_trans_per_m * ad,
                                   options_.sigma_rot_per_rad * options_.sigma_rot_per_rad * std::abs(turn) +
                                       options_.sigma_rot_per_m * options_.sigma_rot_per_m * ad);
  const double dxy = options_.sigma_xy_per_s * options_.sigma_xy_per_s * dt;
  const double dth = options_.sigma_theta_per_s * options_.sigma_theta_per_s * dt;
  const Eigen::Matrix3d diffusion = Eigen::Vector3d(dxy, dxy, dth).asDiagonal();
  for (auto& g : mixture_) {
    const double theta = wrapAngle(g.mean.z() + turn);
    const double c = std::cos(theta);
    const double s = std::sin(theta);
    g.mean = Eigen::Vector3d(g.mean.x() + d * c, g.mean.y() + d * s, theta);
    // Jacobians of (x', y', theta') in the state and in (distance, turn).
    Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
    f(0, 2) = -d * s;
    f(1, 2) = d * c;
    Eigen::Matrix<double, 3, 2> u;
    u << c, -d * s, s, d * c, 0.0, 1.0;
    g.cov = symmetric(f * g.cov * f.transpose() + u * motion_var.asDiagonal() * u.transpose() + diffusion);
  }
}

void CausalUpdateFilter::incorporate(CufGaussian g) {
  constexpr size_t kNone = static_cast<size_t>(-1);
  size_t self = kNone;  // where g already sits in posteriors_ after a fusion
  for (;;) {
    size_t best = kNone;
    double best_d = options_.consent_threshold;
    for (size_t i = 0; i < posteriors_.size(); ++i) {
      if (i == self) continue;
      const double d = consent(posteriors_[i], g);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    if (best == kNone) {
      if (self == kNone) posteriors_.push_back(g);
      return;
    }
    g = fuse(posteriors_[best], g);
    if (self != kNone) {
      posteriors_.erase(posteriors_.begin() + static_cast<std::ptrdiff_t>(self));
      if (self < best) --best;
    }
    posteriors_[best] = g;
    self = best;
  }
}

void CausalUpdateFilter::update(const CufMixture& evidence) {
  posteriors_.clear();
  evidence_used_.assign(evidence.size(), 0);
  const double threshold = options_.consent_threshold;
  for (const auto& p : mixture_) {
    bool used = false;
    for (size_t j = 0; j < evidence.size(); ++j) {
      if (consent(p, evidence[j]) < threshold) {
        incorporate(fuse(p, evidence[j]));
        used = true;
        evidence_used_[j] = 1;
      }
    }
    if (!used) incorporate(p);
  }
  for (size_t j = 0; j < evidence.size(); ++j) {
    if (!evidence_used_[j]) incorporate(evidence[j]);
  }
  mixture_.swap(posteriors_);
  rescalePruneSort();
}

void CausalUpdateFilter::rescalePruneSort() {
  auto rescale = [this] {
    double sum = 0.0;
    for (const auto& g : mixture_) sum += g.weight;
    for (auto& g : mixture_) g.weight /= sum;
  };
  rescale();
  // Insertion sort: stable, heaviest first, and no allocation for a few elements.
  for (size_t i = 1; i < mixture_.size(); ++i) {
    for (size_t j = i; j > 0 && mixture_[j - 1].weight < mixture_[j].weight; --j) std::swap(mixture_[j - 1], mixture_[j]);
  }
  size_t keep = 1;
  while (keep < mixture_.size() && keep < static_cast<size_t>(options_.max_hypotheses) &&
         mixture_[keep].weight >= options_.min_weight) {
    ++keep;
  }
  if (keep < mixture_.size()) {
    mixture_.resize(keep);
    rescale();
  }
}

void CausalUpdateFilter::step(const FrameInput& in) {
  if (!std::isfinite(in.odo.vtrans) || !std::isfinite(in.odo.vrot) || !std::isfinite(in.dt) || in.dt < 0.0) {
    throwInput("cuf: frame " + std::to_string(in.frame) + ": odometry vtrans " + detail::shortDump(Json(in.odo.vtrans)) +
               ", vrot " + detail::shortDump(Json(in.odo.vrot)) + ", dt " + detail::shortDump(Json(in.dt)) +
               " must be finite with dt >= 0");
  }
  predict(in.odo, in.dt);
  if (in.template_id == matching::kBlankTemplate) return;
  auto it = templates_.find(in.template_id);
  if (in.new_template || it == templates_.end()) {
    CufGaussian& t = templates_[in.template_id];
    t = mixture_.front();
    t.weight = options_.evidence_weight;
    return;
  }
  evidence_[0].mean = it->second.mean;
  evidence_[0].cov = it->second.cov + evidence_cov_;
  evidence_[0].weight = options_.evidence_weight;
  update(evidence_);
}

const CufGaussian* CausalUpdateFilter::templatePose(uint32_t template_id) const {
  auto it = templates_.find(template_id);
  return it == templates_.end() ? nullptr : &it->second;
}

Pose2 CausalUpdateFilter::pose() const {
  const Eigen::Vector3d& m = mixture_.front().mean;
  return {m.x(), m.y(), m.z()};
}

double CausalUpdateFilter::distance(const Pose2& a, const Pose2& b) const {
  const double dx = (b.x - a.x) / options_.distance_unit_xy;
  const double dy = (b.y - a.y) / options_.distance_unit_xy;
  const double dt = wrapAngle(b.theta - a.theta) / options_.distance_unit_theta;
  return std::sqrt(dx * dx + dy * dy + dt * dt);
}

CausalUpdateFilter::ImageExtent CausalUpdateFilter::imageExtent() const {
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  for (const auto& g : mixture_) {
    const double sx = 3.0 * std::sqrt(std::max(g.cov(0, 0), 0.0));
    const double sy = 3.0 * std::sqrt(std::max(g.cov(1, 1), 0.0));
    lo_x = std::min(lo_x, g.mean.x() - sx);
    hi_x = std::max(hi_x, g.mean.x() + sx);
    lo_y = std::min(lo_y, g.mean.y() - sy);
    hi_y = std::max(hi_y, g.mean.y() + sy);
  }
  const double side = std::max({hi_x - lo_x, hi_y - lo_y, 1.0});
  ImageExtent e;
  e.cell = side / options_.image_size;
  e.x0 = 0.5 * (lo_x + hi_x) - 0.5 * side;
  e.y0 = 0.5 * (lo_y + hi_y) - 0.5 * side;
  return e;
}

cv::Mat1b CausalUpdateFilter::image() const {
  const int n = options_.image_size;
  const ImageExtent e = imageExtent();
  cv::Mat1d density(n, n, 0.0);
  for (const auto& g : mixture_) {
    const Eigen::Matrix2d s = g.cov.topLeftCorner<2, 2>();
    const double det = s.determinant();
    if (!(det > 0.0) || !std::isfinite(det)) continue;
    const Eigen::Matrix2d inv = s.inverse();
    const double scale = g.weight / (2.0 * kPi * std::sqrt(det));
    for (int r = 0; r < n; ++r) {
      const double dy = e.y0 + (r + 0.5) * e.cell - g.mean.y();
      double* row = density.ptr<double>(r);
      for (int c = 0; c < n; ++c) {
        const double dx = e.x0 + (c + 0.5) * e.cell - g.mean.x();
        const double q = inv(0, 0) * dx * dx + 2.0 * inv(0, 1) * dx * dy + inv(1, 1) * dy * dy;
        row[c] += scale * std::exp(-0.5 * q);
      }
    }
  }
  double max = 0.0;
  cv::minMaxLoc(density, nullptr, &max);
  cv::Mat1b out(n, n, uchar{0});
  if (max > 0.0) density.convertTo(out, CV_8U, 255.0 / max);  // rounds; the maximum maps to 255
  return out;
}

}  // namespace ratvision::slam
