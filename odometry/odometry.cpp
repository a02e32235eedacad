#include "odometry/odometry.h"

#include <cmath>
#include <numbers>
#include <string>

#include "common/error.h"

namespace ratvision::odometry {

std::vector<Pose2> integrate(const std::vector<OdometryStep>& steps,
                             double dt,
                             const Pose2& start) {
  std::vector<Pose2> poses;
  poses.reserve(steps.size());
  Pose2 p = start;
  for (size_t i = 0; i < steps.size(); ++i) {
    if (i > 0) {
      const double vtrans = steps[i].vtrans * dt;
      const double vrot = steps[i].vrot * dt;
      p.theta = wrapAngle(p.theta + vrot);
      p.x = p.x + vtrans * std::cos(p.theta);
      p.y = p.y + vtrans * std::sin(p.theta);
    }
    poses.push_back(p);
  }
  return poses;
}

std::vector<OdometryStep> fromPoses(const std::vector<Pose2>& poses, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) {
    throwInput("odometry from poses: the frame period must be positive and finite, got " +
               std::to_string(dt));
  }
  std::vector<OdometryStep> steps(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    const Pose2& p = poses[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      throwInput("odometry from poses: pose " + std::to_string(i) + " is not finite");
    }
    if (i == 0) continue;
    const Pose2& q = poses[i - 1];
    const double dx = p.x - q.x, dy = p.y - q.y;
    steps[i].vrot = wrapAngle(p.theta - q.theta) / dt;
    steps[i].vtrans = (dx * std::cos(p.theta) + dy * std::sin(p.theta)) / dt;
  }
  return steps;
}

}  // namespace ratvision::odometry
