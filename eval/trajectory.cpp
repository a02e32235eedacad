#include "eval/trajectory.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace ratvision::eval {

Pose2 Similarity2::apply(const Pose2& p) const {
  const double c = std::cos(rotation), s = std::sin(rotation);
  return {scale * (c * p.x - s * p.y) + tx, scale * (s * p.x + c * p.y) + ty, p.theta + rotation};
}

Similarity2 alignUmeyama(const std::vector<Pose2>& estimate,
                         const std::vector<Pose2>& truth,
                         bool with_scale) {
  if (estimate.size() != truth.size()) {
    throwInput("trajectory alignment: the estimated path has " + std::to_string(estimate.size()) +
               " poses, the ground truth " + std::to_string(truth.size()));
  }
  const size_t n = estimate.size();
  if (n < 2) throwInput("trajectory alignment needs at least 2 poses, got " + std::to_string(n));
  Eigen::Matrix2Xd x(2, n), y(2, n);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    x.col(c) << estimate[i].x, estimate[i].y;
    y.col(c) << truth[i].x, truth[i].y;
    if (!x.col(c).allFinite() || !y.col(c).allFinite()) {
      throwInput("trajectory alignment: position " + std::to_string(i) + " is not finite");
    }
  }
  const Eigen::Vector2d mx = x.rowwise().mean(), my = y.rowwise().mean();
  const Eigen::Matrix2Xd xc = x.colwise() - mx, yc = y.colwise() - my;
  const double var_x = xc.squaredNorm() / static_cast<double>(n);
  Similarity2 out;
  if (var_x == 0.0) {  // the estimate does not move: only the translation is defined
    out.tx = my.x() - mx.x();
    out.ty = my.y() - mx.y();
    return out;
  }
  // Umeyama's eq. (38)-(42): Sigma = U D V^T, R = U S V^T with S = diag(1,
  // -1) when det(U) det(V) < 0, c = tr(D S) / var_x, t = my - c R mx.
  const Eigen::Matrix2d sigma = yc * xc.transpose() / static_cast<double>(n);
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d s = Eigen::Matrix2d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(1, 1) = -1;
  const Eigen::Matrix2d r = svd.matrixU() * s * svd.matrixV().transpose();
  const double c = with_scale ? svd.singularValues().dot(s.diagonal()) / var_x : 1.0;
  const Eigen::Vector2d t = my - c * r * mx;
  out.scale = c;
  out.rotation = std::atan2(r(1, 0), r(0, 0));
  out.tx = t.x();
  out.ty = t.y();
  return out;
}

TrajectoryError absoluteTrajectoryError(const std::vector<Pose2>& estimate,
                                        const std::vector<Pose2>& truth,
                                        bool with_scale) {
  TrajectoryError e;
  e.alignment = alignUmeyama(estimate, truth, with_scale);
  double sum = 0;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const Pose2 p = e.alignment.apply(estimate[i]);
    const double d = std::hypot(p.x - truth[i].x, p.y - truth[i].y);
    e.errors.push_back(d);
    sum += d * d;
    e.max = std::max(e.max, d);
  }
  e.rmse = std::sqrt(sum / static_cast<double>(estimate.size()));
  return e;
}

}  // namespace ratvision::eval
