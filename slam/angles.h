#pragma once

// Headings in radians, wrapped as OpenRatSLAM clips them: (-pi, pi]. The
// one wrapAngle is odometry's (it sits below slam).

#include "odometry/odometry.h"

namespace ratvision::slam {

using odometry::wrapAngle;

/// The signed turn from a to b, wrapped to (-pi, pi].
inline double angleDelta(double a, double b) { return wrapAngle(b - a); }

}  // namespace ratvision::slam
