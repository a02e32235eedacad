#pragma once

// RatSLAM's back end behind one interface: a pose cell network or a Causal
// Update filter, chosen by name. Each frame it takes the recognised template
// (from matching::LocalViewCells) and the odometry, and keeps a pose
// estimate in its own space; the experience map (slam/experience_map.h)
// builds the graph from that estimate.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/options.h"
#include "common/types.h"
#include "matching/match.h"
#include "odometry/odometry.h"

namespace ratvision::slam {

/// One frame's input to the back end.
struct FrameInput {
  uint32_t frame = 0;
  /// The recognised or newly learnt template, or matching::kBlankTemplate
  /// (no visual input: path integration only).
  uint32_t template_id = matching::kBlankTemplate;
  bool new_template = false;   // template_id was learnt at this frame
  odometry::OdometryStep odo;  // motion since the previous frame
  double dt = 0.1;             // frame period, seconds (1 / camera_hz)
};

class Backend {
 public:
  virtual ~Backend() = default;
  /// "posecells" or "cuf" (backendNames()).
  virtual std::string name() const = 0;
  /// One frame: path integration by in.odo over in.dt, then the view.
  virtual void step(const FrameInput& in) = 0;
  /// The current estimate in the back end's own space: pose cell units for
  /// the pose cells (x, y in cells, theta in theta cells), metres and radians for the filter.
  virtual Pose2 pose() const = 0;
  /// Distance of two poses of that space, in the unit of the experience
  /// map's exp_delta_pc_threshold (wrap-around where the space wraps).
  virtual double distance(const Pose2& a, const Pose2& b) const = 0;
  /// The belief as an 8-bit image for posecells.png (pose cells: activity
  /// summed over theta, x across, y down).
  virtual cv::Mat1b image() const = 0;
  /// The options in effect, as JSON (OpenRatSLAM's key names).
  virtual Json resolvedOptions() const = 0;

  /// Creates a back end by name from its JSON options; a config error
  /// naming `where` and the key, or listing the valid names.
  static std::unique_ptr<Backend> create(const std::string& name, const Json& options, const std::string& where);
};

/// The back-end names, in the order of `--backend`'s default.
std::vector<std::string> backendNames();

}  // namespace ratvision::slam
