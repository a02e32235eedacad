#pragma once

// Headings in radians, as OpenRatSLAM clips them: (-pi, pi].

#include <cmath>
#include <numbers>

namespace ratvision::slam {

/// The angle wrapped to (-pi, pi].
inline double wrapAngle(double angle) {
  const double a = std::remainder(angle, 2.0 * std::numbers::pi);  // [-pi, pi]
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

/// The signed turn from a to b, wrapped to (-pi, pi].
inline double angleDelta(double a, double b) { return wrapAngle(b - a); }

}  // namespace ratvision::slam
