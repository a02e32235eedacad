#pragma once

// Odometry: the motion between consecutive frames, the second input of
// RatSLAM's back end (the first is the recognised template).

#include <cstddef>
#include <vector>

namespace ratvision::odometry {

/// Motion from the previous frame to this one as RatSLAM's back end takes
/// it: a forward speed and a turn rate over one frame period dt (seconds,
/// 1 / camera_hz). Frame 0 has zero motion.
struct OdometryStep {
  double vtrans = 0.0;  // forward speed, metres per second
  double vrot = 0.0;    // turn rate, radians per second, counter-clockwise positive
};

}  // namespace ratvision::odometry
