// Floor plan and wall textures of the synthetic world.

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "datasets/synthetic_internal.h"

namespace ratvision::datasets::synth_detail {

namespace {

int loopCells(double size, double cell) {
  return std::max(4, static_cast<int>(std::lround(size / cell)));
}

// Value noise on an integer lattice hashed from a seed: smooth, cheap, and
// independent of evaluation order.
double latticeValue(uint64_t seed, int64_t i, int64_t j) {
  Rng rng(mixSeed(seed, static_cast<uint64_t>(i), static_cast<uint64_t>(j)));
  return rng.uniform();
}

double valueNoise(uint64_t seed, double x, double y) {
  double fx = std::floor(x), fy = std::floor(y);
  auto i = static_cast<int64_t>(fx), j = static_cast<int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0 - 2.0 * tx);
  ty = ty * ty * (3.0 - 2.0 * ty);
  double a = latticeValue(seed, i, j), b = latticeValue(seed, i + 1, j);
  double c = latticeValue(seed, i, j + 1), d = latticeValue(seed, i + 1, j + 1);
  return (a + (b - a) * tx) * (1.0 - ty) + (c + (d - c) * tx) * ty;
}

double fbm(uint64_t seed, double x, double y) {
  double sum = 0.0, amp = 0.5, norm = 0.0;
  for (int octave = 0; octave < 3; ++octave) {
    sum += amp * valueNoise(seed + octave, x, y);
    norm += amp;
    x *= 2.0;
    y *= 2.0;
    amp *= 0.5;
  }
  return sum / norm;  // in [0, 1]
}

cv::Vec3d randomColour(Rng& rng, double lo, double hi, double saturation) {
  double grey = rng.uniform(lo, hi);
  cv::Vec3d c;
  for (int k = 0; k < 3; ++k) c[k] = grey * (1.0 + saturation * rng.uniform(-1.0, 1.0));
  return c;
}

// Boundaries of random-width bands along [0, length).
std::vector<double> bandEdges(Rng& rng, double length, double lo, double hi) {
  std::vector<double> edges{0.0};
  while (edges.back() < length) edges.push_back(edges.back() + rng.uniform(lo, hi));
  return edges;
}

size_t bandOf(const std::vector<double>& edges, double u) {
  auto it = std::upper_bound(edges.begin(), edges.end(), u);
  return static_cast<size_t>(std::max<std::ptrdiff_t>(0, it - edges.begin() - 1));
}

// One wall appearance: a base pattern of one of six kinds plus a door and
// posters at seeded positions, so column profiles differ along the wall.
cv::Mat makeTexture(uint64_t style, int cols, int rows) {
  Rng rng(style);
  const double len = cols / kTexelsPerMetre;
  const int kind = rng.uniformInt(0, 5);
  const cv::Vec3d base = randomColour(rng, 110.0, 190.0, 0.25);
  const cv::Vec3d second = randomColour(rng, 60.0, 200.0, 0.35);
  const double scale = rng.uniform(0.25, 0.8);  // pattern size, metres
  const double brick_w = rng.uniform(0.25, 0.5), brick_h = rng.uniform(0.08, 0.16);
  const std::vector<double> bands =
      bandEdges(rng, len, kind == 3 ? 0.4 : 0.08, kind == 3 ? 1.2 : 0.5);
  std::vector<double> band_shade(bands.size());
  for (double& s : band_shade) s = rng.uniform(0.55, 1.3);
  const uint64_t noise_seed = rng.next();

  cv::Mat tex(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r) {
    const double z = kWallHeight - (r + 0.5) / kTexelsPerMetre;  // height above floor
    auto* out = tex.ptr<cv::Vec3b>(r);
    for (int c = 0; c < cols; ++c) {
      const double u = (c + 0.5) / kTexelsPerMetre;
      cv::Vec3d colour = base;
      switch (kind) {
        case 0:  // plaster: fine value noise
          colour *= 0.7 + 0.6 * fbm(noise_seed, u / (0.5 * scale), z / (0.5 * scale));
          break;
        case 1: {  // vertical stripes of two colours
          size_t b = bandOf(bands, u);
          colour = (b % 2 ? second : base) * band_shade[b];
          break;
        }
        case 2: {  // bricks with mortar
          auto row = static_cast<int64_t>(std::floor(z / brick_h));
          double shifted = u + (row % 2 ? 0.5 * brick_w : 0.0);
          auto col = static_cast<int64_t>(std::floor(shifted / brick_w));
          double fu = shifted - col * brick_w, fz = z - row * brick_h;
          if (fu < 0.02 || fz < 0.015) {
            colour = cv::Vec3d(200, 200, 200);
          } else {
            colour *= 0.75 + 0.5 * latticeValue(noise_seed, row, col);
          }
          break;
        }
        case 3: {  // wood panels with gaps and a rail at 1 m
          size_t b = bandOf(bands, u);
          colour = second * band_shade[b] * (z > 1.0 ? 1.15 : 0.9);
          if (u - bands[b] < 0.025 || std::abs(z - 1.0) < 0.03) colour *= 0.35;
          break;
        }
        case 4: {  // square tiles with grout
          auto i = static_cast<int64_t>(std::floor(u / (0.5 * scale)));
          auto j = static_cast<int64_t>(std::floor(z / (0.5 * scale)));
          double fu = u - i * 0.5 * scale, fz = z - j * 0.5 * scale;
          colour *= 0.6 + 0.8 * latticeValue(noise_seed, i, j);
          if (fu < 0.015 || fz < 0.015) colour = cv::Vec3d(70, 70, 70);
          break;
        }
        default: {  // large blotches in two colours
          double t = fbm(noise_seed, u / (2.0 * scale), z / (2.0 * scale));
          t = std::clamp((t - 0.35) * 3.0, 0.0, 1.0);
          colour = base * (1.0 - t) + second * t;
          break;
        }
      }
      if (z < 0.12) colour *= 0.4;  // skirting board
      for (int k = 0; k < 3; ++k) out[c][k] = cv::saturate_cast<uint8_t>(colour[k]);
    }
  }

  auto rect = [&](double u0, double z0, double u1, double z1, const cv::Vec3d& colour) {
    cv::Point a(static_cast<int>(u0 * kTexelsPerMetre),
                static_cast<int>((kWallHeight - z1) * kTexelsPerMetre));
    cv::Point b(static_cast<int>(u1 * kTexelsPerMetre) - 1,
                static_cast<int>((kWallHeight - z0) * kTexelsPerMetre) - 1);
    cv::rectangle(tex, a, b, cv::Scalar(colour[0], colour[1], colour[2]), cv::FILLED);
  };
  if (len >= 1.2 && rng.uniform() < 0.45) {  // a door with a frame and a handle
    double u0 = rng.uniform(0.1, len - 1.0);
    cv::Vec3d wood = randomColour(rng, 35.0, 110.0, 0.3);
    rect(u0 - 0.06, 0.0, u0 + 0.96, 2.11, wood * 0.5);
    rect(u0, 0.0, u0 + 0.9, 2.05, wood);
    rect(u0 + 0.75, 0.95, u0 + 0.82, 1.02, cv::Vec3d(220, 220, 220));
  }
  const int posters = rng.uniformInt(0, 2);
  for (int p = 0; p < posters; ++p) {
    double w = std::min(rng.uniform(0.3, 0.9), 0.8 * len);
    double h = rng.uniform(0.3, 0.8);
    double u0 = rng.uniform(0.0, len - w);
    double z0 = rng.uniform(0.9, 1.5);
    cv::Vec3d paper = randomColour(rng, 40.0, 230.0, 0.7);
    cv::Vec3d ink = randomColour(rng, 20.0, 240.0, 0.7);
    rect(u0, z0, u0 + w, z0 + h, paper);
    double band = rng.uniform(0.2, 0.6);
    rect(u0 + 0.05 * w, z0 + band * h, u0 + 0.95 * w, z0 + (band + 0.2) * h, ink);
  }
  return tex;
}

WallTexture columnMajor(const cv::Mat& tex) {
  WallTexture out;
  out.cols = tex.cols;
  out.rows = tex.rows;
  out.texels.resize(static_cast<size_t>(tex.cols) * tex.rows * 3);
  for (int r = 0; r < tex.rows; ++r) {
    const auto* row = tex.ptr<cv::Vec3b>(r);
    for (int c = 0; c < tex.cols; ++c) {
      uint8_t* t = out.texels.data() + (static_cast<size_t>(c) * tex.rows + r) * 3;
      t[0] = row[c][0];
      t[1] = row[c][1];
      t[2] = row[c][2];
    }
  }
  return out;
}

}  // namespace

uint64_t mixSeed(uint64_t seed, uint64_t stream, uint64_t index) {
  Rng a(seed ^ (stream * 0xd1b54a32d192ed03ULL));
  Rng b(a.next() ^ (index * 0x8cb92ba72f3d8dd7ULL));
  return b.next();
}

double gridLoopWidth(const SynthOptions& options) {
  double cell = options.corridor_width / 2.0;
  return loopCells(options.loop_width, cell) * cell;
}

double gridLoopHeight(const SynthOptions& options) {
  double cell = options.corridor_width / 2.0;
  return loopCells(options.loop_height, cell) * cell;
}

GridMap buildMap(const SynthOptions& options) {
  GridMap map;
  map.cell = options.corridor_width / 2.0;
  const int wc = loopCells(options.loop_width, map.cell);
  const int hc = loopCells(options.loop_height, map.cell);
  // One solid ring of cells around the plan, so every visible face is a cell.
  map.nx = wc + 4;
  map.ny = 2 * hc + 4;
  map.x0 = -2.0 * map.cell;
  map.y0 = -(hc + 2) * map.cell;
  map.solid.assign(static_cast<size_t>(map.nx) * map.ny, 1);
  auto clear = [&](int ix, int iy) { map.solid[static_cast<size_t>(iy) * map.nx + ix] = 0; };
  for (int row : {1, hc + 1, 2 * hc + 1}) {  // corridors along y = -H, 0, H
    for (int ix = 1; ix <= wc + 2; ++ix) {
      clear(ix, row);
      clear(ix, row + 1);
    }
  }
  for (int col : {1, wc + 1}) {  // corridors along x = 0, W
    for (int iy = 1; iy <= 2 * hc + 2; ++iy) {
      clear(col, iy);
      clear(col + 1, iy);
    }
  }

  map.segment_cells = std::max(1, static_cast<int>(std::lround(options.segment_length / map.cell)));
  map.face_segment.assign(map.solid.size() * 4, -1);
  std::map<std::tuple<int, int, int>, int32_t> ids;
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int iy = 0; iy < map.ny; ++iy) {
    for (int ix = 0; ix < map.nx; ++ix) {
      if (!map.isSolid(ix, iy)) continue;
      for (int side = 0; side < 4; ++side) {
        if (map.isSolid(ix + dx[side], iy + dy[side])) continue;
        bool along_y = side == kEast || side == kWest;
        int line = along_y ? ix : iy;
        int chunk = (along_y ? iy : ix) / map.segment_cells;
        auto [it, fresh] = ids.try_emplace({side, line, chunk}, static_cast<int32_t>(ids.size()));
        (void)fresh;
        map.face_segment[(static_cast<size_t>(iy) * map.nx + ix) * 4 + side] = it->second;
      }
    }
  }
  // Renumber in scan order of first appearance (std::map iterates by key).
  std::vector<int32_t> order(ids.size(), -1);
  int32_t next = 0;
  for (int32_t& id : map.face_segment) {
    if (id < 0) continue;
    if (order[id] < 0) order[id] = next++;
    id = order[id];
  }
  return map;
}

void buildTextures(const SynthOptions& options, World& world) {
  int32_t num_segments = 0;
  for (int32_t id : world.map.face_segment) num_segments = std::max(num_segments, id + 1);
  const int cols =
      static_cast<int>(std::lround(world.map.segment_cells * world.map.cell * kTexelsPerMetre));
  const int rows = static_cast<int>(std::lround(kWallHeight * kTexelsPerMetre));
  Rng rng(mixSeed(options.seed, 1, 0));
  // Exactly round(repeat_fraction * (n - 1)) segments, drawn by a partial
  // Fisher-Yates shuffle, copy the texture of an earlier segment.
  std::vector<int32_t> later(std::max(0, num_segments - 1));
  for (size_t i = 0; i < later.size(); ++i) later[i] = static_cast<int32_t>(i + 1);
  const auto copies = static_cast<size_t>(std::lround(options.repeat_fraction * later.size()));
  std::vector<uint8_t> is_copy(num_segments, 0);
  for (size_t i = 0; i < copies; ++i) {
    size_t j = i + rng.next() % (later.size() - i);
    std::swap(later[i], later[j]);
    is_copy[later[i]] = 1;
  }
  world.segment_texture.assign(num_segments, -1);
  world.textures.clear();
  for (int32_t s = 0; s < num_segments; ++s) {
    // Draw both numbers every time so one segment's choice does not shift
    // the others' styles.
    uint64_t style = rng.next();
    int32_t source = s > 0 ? rng.uniformInt(0, s - 1) : 0;
    if (is_copy[s]) {
      world.segment_texture[s] = world.segment_texture[source];
    } else {
      world.segment_texture[s] = static_cast<int32_t>(world.textures.size());
      world.textures.push_back(columnMajor(makeTexture(style, cols, rows)));
    }
  }
}

}  // namespace ratvision::datasets::synth_detail
