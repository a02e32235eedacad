#pragma once

// Odometry that does not come from the images: a CSV file, the synthetic
// world's exact poses, and Gaussian noise added to either.

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "common/options.h"
#include "datasets/synthetic_world.h"
#include "odometry/odometry.h"

namespace ratvision::odometry {

/// Reads odometry for a sequence of num_frames frames from a CSV file with
/// one row per frame 0..num_frames-1, in order (a header row is allowed):
/// either `frame,vtrans,vrot` (m/s, rad/s) or `frame,x,y,theta` (metres,
/// radians), told apart by the first data row's column count; poses are
/// differentiated by fromPoses with dt = 1 / camera_hz. Frame 0's motion is
/// zero whatever its row says. Input errors naming the file and line: a
/// missing, repeated or out-of-order frame, a frame beyond the sequence, a
/// row whose column count differs from the first one's, a value that is not
/// a finite number, poses whose motion is not (they overflow when
/// differentiated); naming the file: no rows, or fewer rows than frames.
std::vector<OdometryStep> loadOdometryCsv(const std::filesystem::path& path,
                                          size_t num_frames,
                                          double camera_hz);

/// The exact odometry of the synthetic world: fromPoses(world.poses(), 1 / camera_hz).
/// The synthetic camera's heading wobbles about its direction of travel
/// (heading_jitter_deg), so integrating this gives back the poses only
/// approximately (see fromPoses).
std::vector<OdometryStep> syntheticOdometry(const datasets::SyntheticWorld& world,
                                            double camera_hz);

/// Gaussian noise for odometry steps.
struct OdometryNoiseOptions {
  double vtrans_sigma = 0.0;  // standard deviation added to each speed, m/s
  double vrot_sigma = 0.0;    // standard deviation added to each turn rate, rad/s
  uint64_t seed = 1;          // seeds the noise (std::mt19937_64)

  template <class V>
  void visit(V& v) {
    v("vtrans_sigma", vtrans_sigma, "std of the noise added to each speed, m/s");
    v("vrot_sigma", vrot_sigma, "std of the noise added to each turn rate, rad/s");
    v("seed", seed, "seeds the noise");
  }
  void check(const std::string& where) const;
};

/// Standard normal numbers from std::mt19937_64(seed) by Box-Muller (the
/// std:: distributions differ between standard libraries; this does not):
/// u1 = 1 - (a >> 11) / 2^53 in (0, 1], u2 = (b >> 11) / 2^53 from two
/// consecutive draws a, b; r = sqrt(-2 ln u1) gives r cos(2 pi u2) and then
/// r sin(2 pi u2).
class NormalStream {
 public:
  explicit NormalStream(uint64_t seed) : engine_(seed) {}
  double next();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A copy of steps with noise added: for each frame i >= 1 in order, one
/// normal for vtrans then one for vrot, scaled by the sigmas; frame 0 (the
/// step into the first frame) is kept as it is. The speed is not clamped (noise can make it negative). Throws a
/// config error when the options fail check().
std::vector<OdometryStep> addNoise(const std::vector<OdometryStep>& steps,
                                   const OdometryNoiseOptions& noise);

}  // namespace ratvision::odometry
