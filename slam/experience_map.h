#pragma once

// RatSLAM's experience map: a graph of experiences (a back-end pose, a
// template and a map position) joined by links that carry the odometric
// transition, relaxed after every frame. The association of a frame with an
// experience follows OpenRatSLAM (its pose cell network's get_action, done
// here on any back end's pose and distance); the map itself follows its
// experience_map.cpp.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/options.h"
#include "common/types.h"
#include "slam/angles.h"
#include "slam/backend.h"

namespace ratvision::slam {

struct ExperienceMapOptions {
  double exp_delta_pc_threshold = 1.0;  // back-end distance beyond which a new experience is made (pose cells: cells)
  double exp_correction = 0.5;          // share of each link's disagreement corrected per relaxation pass, (0, 1]
  int exp_loops = 10;                   // relaxation passes after every frame
  double exp_initial_em_deg = 90.0;     // heading of the map at the first frame, degrees

  template <class V>
  void visit(V& v) {
    v("exp_delta_pc_threshold", exp_delta_pc_threshold, "back-end distance that makes a new experience");
    v("exp_correction", exp_correction, "share of a link's disagreement corrected per pass, (0, 1]");
    v("exp_loops", exp_loops, "relaxation passes per frame");
    v("exp_initial_em_deg", exp_initial_em_deg, "map heading at the first frame, degrees");
  }
  void check(const std::string& where) const;
};

struct Experience {
  uint32_t id = 0;
  uint32_t frame = 0;        // the frame that made it
  uint32_t template_id = 0;  // the view it was made with
  Pose2 backend_pose;        // the back end's estimate when it was made (its own space)
  Pose2 map;                 // map position (metres) and heading (radians), moved by relaxation
  std::vector<uint32_t> links_from, links_to;  // link ids
};

struct Link {
  uint32_t from = 0, to = 0;  // experience ids
  uint32_t frame = 0;         // the frame that made it
  double d = 0.0;             // distance travelled, metres
  double heading = 0.0;       // direction of travel relative to from's heading, radians
  double facing = 0.0;        // heading change relative to from's heading, radians
  double delta_time_s = 0.0;  // time between the two experiences' frames along the path
  bool loop_closure = false;  // to an existing experience made more than min_gap frames earlier
};

enum class MapAction {
  kNone,    // stayed at the current experience (or no view)
  kCreate,  // made a new experience, linked from the current one
  kLink,    // moved to an existing experience (linked unless a link existed)
};
std::string toString(MapAction action);  // "none", "create", "link"

/// What one frame did to the map.
struct MapStep {
  MapAction action = MapAction::kNone;
  int64_t experience = -1;    // current experience after the frame (-1 before the first)
  bool loop_closure = false;  // kLink to an experience made more than min_gap frames earlier
  Pose2 map_pose;             // the map's estimate of this frame: current experience + odometry since
};

class ExperienceMap {
 public:
  /// min_gap (frames) decides which links are loop closures.
  ExperienceMap(const ExperienceMapOptions& options, size_t min_gap);

  /// One frame, after the back end has taken it: integrates the odometry,
  /// associates the view with an experience by the back end's pose and
  /// distance, then relaxes the graph exp_loops times.
  MapStep step(const FrameInput& in, const Backend& backend);

  /// `passes` more relaxation passes over every link, as step() does
  /// exp_loops of them (OpenRatSLAM's iterate is a call of its own too).
  /// Positions are bit for bit those of evaluating every link in every
  /// pass; links that would leave their ends unchanged are skipped (see
  /// the .cpp), so the cost follows what the passes change.
  void relax(int passes);

  /// Link evaluations made by relax() so far (skipped links not counted).
  uint64_t linkEvaluations() const { return link_evaluations_; }

  const std::vector<Experience>& experiences() const { return experiences_; }
  const std::vector<Link>& links() const { return links_; }
  const ExperienceMapOptions& options() const { return options_; }

 private:
  void create(const FrameInput& in, const Pose2& backend_pose);
  bool link(uint32_t from, uint32_t to, uint32_t frame, bool loop_closure);
  void setCurrent(uint32_t id);
  // A change of e's position or heading: e moved once more, and every
  // experience with a link at e is marked for the next visit.
  void moved(uint32_t e);
  int64_t nextDirty(size_t from) const;  // the first experience >= from with a dirty link from it, or -1

  ExperienceMapOptions options_;
  size_t min_gap_;
  std::vector<Experience> experiences_;
  std::vector<Link> links_;
  std::vector<std::vector<uint32_t>> by_template_;  // experiences per template id
  int64_t current_ = -1;
  int64_t previous_template_ = -1;
  // Odometry integrated since the current experience (OpenRatSLAM's accum_delta_*).
  double accum_x_ = 0.0, accum_y_ = 0.0, accum_facing_ = 0.0, accum_time_s_ = 0.0;
  // The dirty set of relax(): how often relaxation has changed each
  // experience, each link's view of its two ends' counts at its last
  // evaluation (a link is dirty when either differs), and a bit per
  // experience id that some link from it may be dirty (the passes' order
  // is experience by experience, so the bits are scanned word by word).
  std::vector<uint64_t> moves_;
  std::vector<std::array<uint64_t, 2>> seen_;
  std::vector<uint64_t> from_dirty_;
  uint64_t link_evaluations_ = 0;

  friend struct ExperienceMapTestAccess;  // tests/slam/plain_relaxation.h: the plain loop as a reference
};

}  // namespace ratvision::slam
