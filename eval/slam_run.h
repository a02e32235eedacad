#pragma once

// RatSLAM's back end run over a front end's learning events and odometry:
// a back end (pose cells or the Causal Update filter) and the experience
// map, frame by frame, and the map scored against ground truth. Pure
// computation: eval/slam_files.h writes the files.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/options.h"
#include "common/types.h"
#include "datasets/ground_truth.h"
#include "eval/metrics.h"
#include "eval/result_files.h"
#include "odometry/odometry_sources.h"
#include "odometry/visual_odometry.h"
#include "slam/experience_map.h"

namespace ratvision::eval {

/// A back-end configuration: {"source", "odometry", "odometry_noise",
/// "posecells", "cuf", "experience_map"}, every section optional; the keys of each section are
/// OpenRatSLAM's configuration keys.
struct SlamSettings {
  std::string name;    // preset name, or the file's stem
  std::string source;  // where the values come from
  odometry::VisualOdometryOptions odometry;  // also the frame rate (camera_hz) of every odometry source
  odometry::OdometryNoiseOptions odometry_noise;  // added to every odometry source (default: none)
  Json posecells = Json::object();
  Json cuf = Json::object();
  slam::ExperienceMapOptions experience_map;
  std::string where;  // "config/slam/<name>.json" or the file, for errors
  /// The section of a back end by its name ("posecells", "cuf").
  const Json& backendOptions(const std::string& backend) const;
  /// Every value (the back ends' sections as given; their resolved options
  /// are in each run), for results.json.
  Json toJson() const;
};

/// Parses and checks a back-end configuration (every section, and that the
/// back ends can be made from it); config errors name `where` and the key.
SlamSettings parseSlamSettings(const Json& json, const std::string& name, const std::string& where);
SlamSettings loadSlamSettings(const std::filesystem::path& path);
/// The presets of config/slam/*.json, sorted by name; and one by name (a
/// config error lists the names).
const std::vector<SlamSettings>& builtinSlamPresets();
const SlamSettings& findSlamPreset(const std::string& name);

/// The replay rows of a learning-mode run: each frame's template (blank
/// for blank frames and frames without an event) and its odometry.
std::vector<ReplayRow> replayRows(const std::vector<matching::LearningEvent>& events,
                                  const std::vector<odometry::OdometryStep>& odometry);

/// One frame of a back-end run.
struct FrameRecord {
  uint32_t frame = 0;
  uint32_t template_id = matching::kBlankTemplate;
  bool new_template = false;
  Pose2 backend_pose;  // the back end's estimate after the frame, in its own space
  slam::MapStep map;
};

/// One loop closure of the map (a claim as learning mode counts them, with
/// experiences in place of templates), and how far apart its two frames
/// truly are.
struct MapClaim {
  LoopClaim claim;                    // template_id: the experience; template_frame: the frame that made it
  std::optional<double> distance_m;  // between the two frames' ground-truth positions, when positions exist
};

struct MapMetrics {
  size_t loop_closures = 0;  // claims: frames at an experience made more than min_gap frames earlier
  /// The claims scored as learning mode scores templates: expected, TP, FP,
  /// soft, precision, recall and their chance values (templates unused).
  LearningMetrics lc;
  size_t loop_closure_links = 0;  // frames that moved the map to such an experience
  size_t experiences = 0, links = 0;
  std::optional<double> ate_rmse_m, ate_max_m;  // when ground-truth positions exist
  bool scored = true;  // false: no ground truth (a replay without --gt), the loop-closure counts are not scored
  std::vector<MapClaim> claims;  // every loop closure, in frame order
};

struct SlamRun {
  std::string label;   // the descriptor run ("replay" for a replay file)
  std::string preset;  // descriptor preset, empty if none
  std::string backend;
  Json backend_options;
  std::vector<ReplayRow> input;
  std::vector<FrameRecord> frames;
  std::vector<slam::Experience> experiences;
  std::vector<slam::Link> links;
  cv::Mat1b belief;  // the back end's image() at the end
  MapMetrics map;
  std::optional<LearningMetrics> front_end;  // the store's own claims on the same frames
  double backend_ms_per_frame = 0.0;
  double map_ms_per_frame = 0.0;
};

/// Runs a back end and the experience map over the rows; dt is the frame
/// period in seconds (1 / camera_hz). `replay_file`, when given, is the
/// replay the rows were read from (frame f on line f + 2, as readReplayCsv
/// requires): an error of the back end or the map at a frame is rethrown
/// (same kind) as "FILE:LINE: frame F: ...".
/// The back end's input for one replay row at time step `dt`. A template
/// id above `largest` (the largest seen so far, -1 at the start; updated)
/// is a new template.
slam::FrameInput frameInputOf(const ReplayRow& row, double dt, int64_t& largest);

SlamRun runBackend(const std::vector<ReplayRow>& input, const std::string& backend,
                   const SlamSettings& settings, double dt, size_t min_gap, const std::string& replay_file = "");

/// The map's loop closures against one-sequence ground truth, counted per
/// frame as learning mode counts templates (docs/metrics.md), with
/// experiences in place of templates; and the trajectory error of the
/// experiences' map positions against the ground-truth positions of the
/// frames that made them, after a similarity alignment, when positions are
/// given.
MapMetrics evaluateMap(const SlamRun& run, const datasets::GroundTruth& gt, size_t min_gap,
                       const std::vector<Pose2>* positions);

}  // namespace ratvision::eval
