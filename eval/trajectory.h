#pragma once

// Trajectory error: a similarity alignment (Umeyama 1991) of an estimated
// path to ground-truth positions, and the absolute trajectory error after it.

#include <cstddef>
#include <vector>

#include "common/types.h"

namespace ratvision::eval {

/// A 2-D similarity p -> scale * R(rotation) * p + (tx, ty).
struct Similarity2 {
  double scale = 1.0;
  double rotation = 0.0;  // radians, counter-clockwise
  double tx = 0.0;        // metres
  double ty = 0.0;        // metres
  /// The transformed position; the heading is turned by `rotation`.
  Pose2 apply(const Pose2& p) const;
};

/// The similarity that maps the estimated positions onto the true ones with
/// the least sum of squared distances (Umeyama 1991, "Least-squares
/// estimation of transformation parameters between two point patterns"; a
/// reflection is never chosen). with_scale false fixes the scale at 1 (a
/// rigid alignment). Headings are ignored. Input errors: the two paths
/// differ in length, fewer than 2 poses, a non-finite position.
/// Degenerate cases, documented results rather than errors:
///  - all estimated positions equal: no rotation or scale can be told, so
///    the result is the translation that puts the estimate on the true
///    centroid (scale 1, rotation 0);
///  - all true positions equal (and the estimate moves): scale 0 with
///    with_scale (every point maps onto the true one, error 0), or the
///    rotation that the SVD of a zero matrix gives, 0, without it.
Similarity2 alignUmeyama(const std::vector<Pose2>& estimate,
                         const std::vector<Pose2>& truth,
                         bool with_scale = true);

/// The absolute trajectory error after alignment: the distances between
/// aligned estimated and true positions, metres.
struct TrajectoryError {
  Similarity2 alignment;
  double rmse = 0.0;           // root mean square distance
  double max = 0.0;            // largest distance
  std::vector<double> errors;  // per pose
};

/// alignUmeyama, then the distances; the same input errors.
TrajectoryError absoluteTrajectoryError(const std::vector<Pose2>& estimate,
                                        const std::vector<Pose2>& truth,
                                        bool with_scale = true);

}  // namespace ratvision::eval
