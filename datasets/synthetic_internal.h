#pragma once

// Internals of the synthetic world shared by its .cpp files; not installed.

#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/synthetic_world.h"

namespace ratvision::datasets::synth_detail {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWallHeight = 2.5;    // metres
constexpr double kCameraHeight = 1.2;  // metres
constexpr double kTexelsPerMetre = 64.0;
constexpr double kFogDistance = 9.0;  // metres at which brightness falls to ~60 %

/// splitmix64: tiny, seedable, and the same on every platform (std::
/// distributions are implementation-defined).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int uniformInt(int lo, int hi_inclusive) {
    return lo + static_cast<int>(next() % static_cast<uint64_t>(hi_inclusive - lo + 1));
  }
  /// Standard normal by Box-Muller.
  double normal() {
    double u1 = 1.0 - uniform();  // (0, 1]
    double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  uint64_t state_;
};

/// A seed for stream `stream` of item `index` under the world seed.
uint64_t mixSeed(uint64_t seed, uint64_t stream, uint64_t index);

/// Faces of a solid cell: the side of the cell the face lies on.
enum Side { kEast = 0, kWest = 1, kNorth = 2, kSouth = 3 };

/// Occupancy grid of square cells; cells outside the grid count as solid.
struct GridMap {
  int nx = 0;
  int ny = 0;
  double cell = 1.0;                  // metres
  double x0 = 0.0;                    // world x of the grid's left edge, metres
  double y0 = 0.0;                    // world y of the grid's bottom edge, metres
  std::vector<uint8_t> solid;         // nx * ny, row iy major
  std::vector<int32_t> face_segment;  // 4 per cell: wall segment id, -1 = no face
  int segment_cells = 1;              // cells per wall segment

  bool isSolid(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return true;
    return solid[static_cast<size_t>(iy) * nx + ix] != 0;
  }
};

/// One texture per distinct appearance, stored column-major (one texture
/// column contiguous, BGR) because the renderer walks walls by column.
struct WallTexture {
  int cols = 0;
  int rows = 0;
  std::vector<uint8_t> texels;  // cols * rows * 3
  const uint8_t* column(int c) const { return texels.data() + static_cast<size_t>(c) * rows * 3; }
};

/// A centreline piece: a straight (curvature 0) or a circular arc.
struct Piece {
  double x = 0.0, y = 0.0, heading = 0.0;  // start, metres and radians
  double length = 0.0;                     // metres
  double curvature = 0.0;                  // 1/metres, positive turns left
  double start_s = 0.0;                    // route distance at the start, metres
};

struct CentrePoint {
  double x = 0.0, y = 0.0, heading = 0.0, curvature = 0.0;
};

struct Route {
  std::vector<Piece> pieces;
  double length = 0.0;
  /// The centreline at distance s in [0, length).
  CentrePoint at(double s) const;
};

struct World {
  GridMap map;
  std::vector<WallTexture> textures;
  std::vector<int32_t> segment_texture;  // wall segment id -> texture index
  Route route;
  std::vector<float> unit_noise;  // standard normal samples, zero mean, unit std
  double jitter_phase[3] = {0.0, 0.0, 0.0};
};

/// The floor plan (two stacked loops sharing the middle corridor) with its
/// wall segments numbered in scan order.
GridMap buildMap(const SynthOptions& options);
/// Assigns textures to the map's wall segments, copying some on purpose.
void buildTextures(const SynthOptions& options, World& world);
/// The route's centreline for options.layout.
Route buildRoute(const SynthOptions& options, const GridMap& map);

/// Width and height of the loops as laid out on the grid (whole cells).
double gridLoopWidth(const SynthOptions& options);
double gridLoopHeight(const SynthOptions& options);

}  // namespace ratvision::datasets::synth_detail
