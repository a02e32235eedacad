#pragma once

namespace ratvision {

/// A planar pose: position in metres, heading in radians.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

}  // namespace ratvision
