#pragma once

// Odometry: the motion between consecutive frames, the second input of
// RatSLAM's back end (the first is the recognised template).

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "common/types.h"

namespace ratvision::odometry {

/// Motion from the previous frame to this one as RatSLAM's back end takes
/// it: a forward speed and a turn rate over one frame period dt (seconds,
/// 1 / camera_hz). Frame 0 has zero motion.
struct OdometryStep {
  double vtrans = 0.0;  // forward speed, metres per second
  double vrot = 0.0;    // turn rate, radians per second, counter-clockwise positive
};

/// An angle in (-pi, pi], by OpenRatSLAM's clip_rad_180 (whole turns added
/// or taken away one at a time, so nearby angles come back bit for bit).
/// Inline: the experience map's relaxation calls it twice per link.
inline double wrapAngle(double angle) {
  if (angle > -std::numbers::pi && angle <= std::numbers::pi) return angle;
  // A guard for angles far from zero, where the loops would take long, and
  // for non-finite ones, which never end.
  if (!std::isfinite(angle)) return angle;
  if (std::abs(angle) > 64 * std::numbers::pi) angle = std::remainder(angle, 2 * std::numbers::pi);
  while (angle > std::numbers::pi) angle -= 2.0 * std::numbers::pi;
  while (angle <= -std::numbers::pi) angle += 2.0 * std::numbers::pi;
  return angle;
}

/// Dead reckoning: poses[0] = start and, for i >= 1, the order of
/// OpenRatSLAM's ExperienceMap::on_odo: theta_i = wrap(theta_{i-1} +
/// vrot_i dt) first, then x_i = x_{i-1} + vtrans_i dt cos(theta_i) and
/// y_i likewise with sin. steps[0] is not used (OpenRatSLAM's experience map
/// drops the first odometry message too). One pose per step; headings are
/// wrapped to (-pi, pi] from frame 1 on.
std::vector<Pose2> integrate(const std::vector<OdometryStep>& steps, double dt, const Pose2& start);

/// The inverse of integrate: step 0 is zero; for i >= 1, vrot_i =
/// wrap(theta_i - theta_{i-1}) / dt and vtrans_i is the displacement
/// projected on the new heading theta_i, (dx cos theta_i + dy sin theta_i) /
/// dt, so integrate(fromPoses(p), dt, p[0]) gives p back (to rounding, with
/// wrapped headings) for a unicycle path, one that turns and then moves along
/// its new heading. When the heading is not the direction of travel (a camera
/// yawing on a straight path, a sideways step, a path that moves before it
/// turns), the sideways part of each displacement is lost and the forward
/// part shrinks by the cosine of the angle between them, so the integrated
/// path departs from p. A negative vtrans means moving backwards. Throws an
/// input error for dt <= 0 or a non-finite pose value.
std::vector<OdometryStep> fromPoses(const std::vector<Pose2>& poses, double dt);

}  // namespace ratvision::odometry
