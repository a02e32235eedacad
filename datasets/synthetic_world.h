#pragma once

// A seeded synthetic corridor world: a floor plan of two rectangular loops sharing
// a middle corridor, walls with procedural textures (some repeated on purpose
// for perceptual aliasing), a forward pinhole camera rendered by ray casting,
// and a route of several laps with per-frame ground-truth poses. It is the
// project's built-in default data and test fixture.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/options.h"
#include "common/types.h"
#include "datasets/sequence.h"

namespace ratvision::datasets {

struct SynthOptions {
  int width = 320;                      // image width, pixels
  int height = 240;                     // image height, pixels
  double fov_deg = 75.0;                // horizontal field of view, degrees
  std::string layout = "figure_eight";  // route: "figure_eight" or "loop" (outer ring)
  int laps = 2;                         // times the route is driven
  uint64_t seed = 1;                    // seeds textures, jitter, noise and shake
  double loop_width = 8.0;              // centreline width of each loop, metres
  double loop_height = 6.0;             // centreline height of each loop, metres
  double corridor_width = 2.0;          // wall to wall, metres; the grid cell is half of it
  double segment_length = 2.0;          // wall length carrying one texture, metres (whole cells)
  double repeat_fraction = 0.15;        // share of wall segments copying an earlier one's texture
  double speed = 0.12;                  // distance driven per frame, metres
  double turn_radius = 0.8;             // centreline radius of the rounded corners, metres
  double lateral_offset = 0.2;          // extra sideways offset per lap (alternating sides), metres
  double heading_jitter_deg = 3.0;      // amplitude of the smooth heading wobble, degrees
  double lap_gain = 0.8;                // brightness gain of laps after the first, 1 = none
  double lap_gamma = 1.0;       // gamma of laps after the first (out = gain*in^gamma), 1 = none
  double noise_sigma = 2.0;     // Gaussian sensor noise, grey levels (0-255)
  double shake_px = 0.0;        // std of the per-frame image offset, pixels
  double shake_roll_deg = 0.0;  // std of the per-frame image rotation, degrees

  template <class V>
  void visit(V& v) {
    v("width", width, "image width, pixels");
    v("height", height, "image height, pixels");
    v("fov_deg", fov_deg, "horizontal field of view, degrees");
    v("layout", layout, "route: figure_eight or loop");
    v("laps", laps, "times the route is driven");
    v("seed", seed, "seeds textures, jitter, noise and shake");
    v("loop_width", loop_width, "centreline width of each loop, metres");
    v("loop_height", loop_height, "centreline height of each loop, metres");
    v("corridor_width", corridor_width, "wall to wall, metres");
    v("segment_length", segment_length, "wall length carrying one texture, metres");
    v("repeat_fraction", repeat_fraction, "share of wall segments copying another's texture");
    v("speed", speed, "distance driven per frame, metres");
    v("turn_radius", turn_radius, "centreline radius of rounded corners, metres");
    v("lateral_offset", lateral_offset, "sideways offset added per lap, metres");
    v("heading_jitter_deg", heading_jitter_deg, "heading wobble amplitude, degrees");
    v("lap_gain", lap_gain, "brightness gain of laps after the first");
    v("lap_gamma", lap_gamma, "gamma of laps after the first");
    v("noise_sigma", noise_sigma, "Gaussian sensor noise, grey levels");
    v("shake_px", shake_px, "std of per-frame image offset, pixels");
    v("shake_roll_deg", shake_roll_deg, "std of per-frame image rotation, degrees");
  }
  void check(const std::string& where) const;
};

/// Sideways offset of lap k from the route's centreline in metres, positive
/// to the left of travel: 0, +d, -d, +2d, -2d, ... with d = lateral_offset.
double lapLateralOffset(const SynthOptions& options, size_t lap);

namespace synth_detail {
struct World;
}

class SyntheticWorld {
 public:
  /// Builds the map, textures and route; throws a config error when the
  /// options fail check().
  explicit SyntheticWorld(const SynthOptions& options);
  ~SyntheticWorld();
  SyntheticWorld(SyntheticWorld&&) noexcept;
  SyntheticWorld& operator=(SyntheticWorld&&) noexcept;

  /// Number of frames of the whole run.
  size_t size() const { return poses_.size(); }
  /// Frame `frame` as 8-bit BGR at width x height. Thread-safe; the bytes
  /// depend only on the options and the frame index, not on render order.
  cv::Mat render(size_t frame) const;
  /// Ground-truth camera pose per frame (metres, radians, y up, theta
  /// counter-clockwise from +x).
  const std::vector<Pose2>& poses() const { return poses_; }
  /// 0-based lap of a frame; an input error beyond the last frame.
  size_t lapOf(size_t frame) const;
  /// Centreline length of one lap, metres.
  double lapLength() const;
  /// Number of wall segments, and of distinct textures among them.
  size_t numWallSegments() const;
  size_t numWallTextures() const;
  const SynthOptions& options() const { return options_; }

 private:
  SynthOptions options_;
  std::unique_ptr<synth_detail::World> world_;
  std::vector<Pose2> poses_;
  std::vector<uint32_t> laps_;
};

/// The synthetic world as a Sequence; frames are rendered when asked for.
std::unique_ptr<Sequence> openSynthetic(const SynthOptions& options);
/// The same for a world already built (its poses read first, say).
std::unique_ptr<Sequence> openSynthetic(SyntheticWorld world);

/// Writes every frame as frame_000000.png ... and poses.csv (header
/// frame,x,y,theta) into dir, which must exist (else an output error).
void writeSyntheticDataset(const SyntheticWorld& world, const std::filesystem::path& dir);

}  // namespace ratvision::datasets
