// Options, route simulation, rendering and output of the synthetic world.

#include "datasets/synthetic_world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/file_io.h"
#include "datasets/synthetic_internal.h"

namespace ratvision::datasets {

using synth_detail::kPi;
using synth_detail::Rng;

namespace {

constexpr double kRampLength = 4.0;  // metres over which a lap blends to its offset
constexpr size_t kMaxFrames = 10'000'000;
constexpr size_t kNoiseTableSize = 4096;
constexpr int kSubSteps = 16;  // integration steps per frame along the route

double lapRouteLength(const SynthOptions& o) {
  double w = synth_detail::gridLoopWidth(o), h = synth_detail::gridLoopHeight(o);
  return o.layout == "loop" ? 2 * w + 4 * h : 4 * w + 4 * h;  // before rounding corners
}

// Bilinear rotation by `angle` (counter-clockwise as seen) about (cx, cy),
// replicating the border. Our own loop rather than cv::warpAffine: it stays
// on the calling thread and gives the same bytes with any OpenCV build.
cv::Mat rotateAbout(const cv::Mat& src, double cx, double cy, double angle) {
  cv::Mat dst(src.size(), src.type());
  const double ca = std::cos(angle), sa = std::sin(angle);
  const int w = src.cols, h = src.rows;
  const uint8_t* base = src.data;
  const size_t step = src.step[0];
  constexpr int kBias = 1 << 14;  // keeps coordinates positive so truncation floors
  for (int r = 0; r < h; ++r) {
    uint8_t* out = dst.ptr<uint8_t>(r);
    double dy = r - cy;
    // Source coordinates in 1/65536 pixel, stepped along the row.
    auto xs = static_cast<int64_t>(std::lround((-sa * dy - ca * cx + cx + kBias) * 65536.0));
    auto ys = static_cast<int64_t>(std::lround((ca * dy - sa * cx + cy + kBias) * 65536.0));
    const auto dxs = static_cast<int64_t>(std::lround(ca * 65536.0));
    const auto dys = static_cast<int64_t>(std::lround(sa * 65536.0));
    for (int c = 0; c < w; ++c, out += 3, xs += dxs, ys += dys) {
      int ix = static_cast<int>(xs >> 16) - kBias, iy = static_cast<int>(ys >> 16) - kBias;
      int wx = static_cast<int>((xs >> 8) & 255), wy = static_cast<int>((ys >> 8) & 255);
      int x0 = std::clamp(ix, 0, w - 1), x1 = std::clamp(ix + 1, 0, w - 1);
      int y0 = std::clamp(iy, 0, h - 1), y1 = std::clamp(iy + 1, 0, h - 1);
      const uint8_t* row0 = base + y0 * step;
      const uint8_t* row1 = base + y1 * step;
      for (int k = 0; k < 3; ++k) {
        int top = row0[x0 * 3 + k] * (256 - wx) + row0[x1 * 3 + k] * wx;
        int bottom = row1[x0 * 3 + k] * (256 - wx) + row1[x1 * 3 + k] * wx;
        out[k] = static_cast<uint8_t>((top * (256 - wy) + bottom * wy + 32768) >> 16);
      }
    }
  }
  return dst;
}

}  // namespace

void SynthOptions::check(const std::string& where) const {
  checkRange(where, "width", width, 8, 8192);
  checkRange(where, "height", height, 8, 8192);
  checkRange(where, "fov_deg", fov_deg, 10.0, 170.0);
  if (layout != "figure_eight" && layout != "loop") {
    throwConfig(where + ": key 'layout' = \"" + layout +
                "\" is unknown; valid layouts: figure_eight, loop");
  }
  checkRange(where, "laps", laps, 1, 1000);
  checkRange(where, "corridor_width", corridor_width, 0.5, 50.0);
  checkRange(where, "loop_width", loop_width, 2.0 * corridor_width, 1000.0);
  checkRange(where, "loop_height", loop_height, 2.0 * corridor_width, 1000.0);
  checkRange(where, "segment_length", segment_length, 0.1, 1000.0);
  checkRange(where, "repeat_fraction", repeat_fraction, 0.0, 1.0);
  checkRange(where, "speed", speed, 1e-3, corridor_width);
  double short_side =
      std::min(synth_detail::gridLoopWidth(*this), synth_detail::gridLoopHeight(*this));
  checkRange(where, "turn_radius", turn_radius, 0.05, short_side / 2.0);
  checkRange(where, "lateral_offset", lateral_offset, 0.0, corridor_width / 2.0);
  double max_offset = lapLateralOffset(*this, static_cast<size_t>(laps - 1));
  if (laps > 2) max_offset = std::max(max_offset, lapLateralOffset(*this, laps - 2));
  max_offset = std::abs(max_offset);
  double allowed = std::min(corridor_width / 2.0 - 0.25, turn_radius - 0.05);
  if (max_offset > allowed) {
    std::ostringstream msg;
    msg << where << ": key 'lateral_offset' = " << lateral_offset << " with laps = " << laps
        << " puts a lap " << max_offset << " m off the centreline; at most " << allowed
        << " m fits the corridor and turn_radius";
    throwConfig(msg.str());
  }
  checkRange(where, "heading_jitter_deg", heading_jitter_deg, 0.0, 30.0);
  checkRange(where, "lap_gain", lap_gain, 0.0, 10.0);
  checkRange(where, "lap_gamma", lap_gamma, 0.05, 20.0);
  checkRange(where, "noise_sigma", noise_sigma, 0.0, 100.0);
  checkRange(where, "shake_px", shake_px, 0.0, 100.0);
  checkRange(where, "shake_roll_deg", shake_roll_deg, 0.0, 45.0);
  if (laps * lapRouteLength(*this) / speed > static_cast<double>(kMaxFrames)) {
    throwConfig(where + ": key 'speed' = " + Json(speed).dump() +
                " with laps = " + std::to_string(laps) + " gives more than " +
                std::to_string(kMaxFrames) + " frames");
  }
}

double lapLateralOffset(const SynthOptions& options, size_t lap) {
  if (lap == 0) return 0.0;
  double steps = static_cast<double>((lap + 1) / 2);
  return (lap % 2 ? 1.0 : -1.0) * steps * options.lateral_offset;
}

SyntheticWorld::SyntheticWorld(const SynthOptions& options)
    : options_(options), world_(std::make_unique<synth_detail::World>()) {
  options_.check("synthetic world");
  auto& w = *world_;
  w.map = synth_detail::buildMap(options_);
  synth_detail::buildTextures(options_, w);
  w.route = synth_detail::buildRoute(options_, w.map);

  Rng noise_rng(synth_detail::mixSeed(options_.seed, 3, 0));
  std::vector<double> noise(kNoiseTableSize);
  double mean = 0.0, sq = 0.0;
  for (double& n : noise) {
    n = noise_rng.normal();
    mean += n;
  }
  mean /= noise.size();
  for (double n : noise) sq += (n - mean) * (n - mean);
  double sd = std::sqrt(sq / noise.size());
  w.unit_noise.resize(noise.size());
  for (size_t i = 0; i < noise.size(); ++i)
    w.unit_noise[i] = static_cast<float>((noise[i] - mean) / sd);

  Rng jitter_rng(synth_detail::mixSeed(options_.seed, 4, 0));
  for (double& phase : w.jitter_phase) phase = jitter_rng.uniform(0.0, 2.0 * kPi);

  // Drive at constant speed along the offset path: a point `offset` to the
  // left of a centreline of curvature k moves (1 - offset k) per unit of s.
  const double lap_len = w.route.length;
  const double total = lap_len * options_.laps;
  const double ramp = std::min(kRampLength, lap_len / 4.0);
  const double amp = options_.heading_jitter_deg * kPi / 180.0;
  auto smooth = [](double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
  };
  double s = 0.0;
  while (s < total - 1e-9) {
    auto lap = static_cast<size_t>(s / lap_len);
    lap = std::min(lap, static_cast<size_t>(options_.laps - 1));
    double sl = s - lap * lap_len;
    double target = lapLateralOffset(options_, lap);
    double previous = lap == 0 ? 0.0 : lapLateralOffset(options_, lap - 1);
    double offset = previous + (target - previous) * smooth(sl / ramp);
    synth_detail::CentrePoint c = w.route.at(sl);
    double jitter = amp * (0.5 * std::sin(2 * kPi * s / 9.7 + w.jitter_phase[0]) +
                           0.3 * std::sin(2 * kPi * s / 4.3 + w.jitter_phase[1]) +
                           0.2 * std::sin(2 * kPi * s / 17.9 + w.jitter_phase[2]));
    Pose2 pose;
    pose.x = c.x - std::sin(c.heading) * offset;
    pose.y = c.y + std::cos(c.heading) * offset;
    // Face the direction of travel, which tilts while the offset changes.
    double t = std::clamp(sl / ramp, 0.0, 1.0);
    double drift = (target - previous) * 6.0 * t * (1.0 - t) / ramp;
    double tilt = std::atan2(drift, std::max(0.2, 1.0 - offset * c.curvature));
    pose.theta = std::remainder(c.heading + tilt + jitter, 2.0 * kPi);
    poses_.push_back(pose);
    laps_.push_back(static_cast<uint32_t>(lap));
    // Sub-steps keep the speed constant across the joins of straights and arcs.
    for (int k = 0; k < kSubSteps; ++k) {
      double sk = s - lap * lap_len;
      double ok = previous + (target - previous) * smooth(sk / ramp);
      double curvature = w.route.at(std::min(sk, lap_len)).curvature;
      s += options_.speed / kSubSteps / std::max(0.2, 1.0 - ok * curvature);
    }
  }
}

SyntheticWorld::~SyntheticWorld() = default;
SyntheticWorld::SyntheticWorld(SyntheticWorld&&) noexcept = default;
SyntheticWorld& SyntheticWorld::operator=(SyntheticWorld&&) noexcept = default;

size_t SyntheticWorld::lapOf(size_t frame) const {
  if (frame >= laps_.size()) {
    throwInput("synthetic world: frame " + std::to_string(frame) + " is out of range; it has " +
               std::to_string(laps_.size()) + " frames");
  }
  return laps_[frame];
}

double SyntheticWorld::lapLength() const { return world_->route.length; }
size_t SyntheticWorld::numWallSegments() const { return world_->segment_texture.size(); }
size_t SyntheticWorld::numWallTextures() const { return world_->textures.size(); }

cv::Mat SyntheticWorld::render(size_t frame) const {
  if (frame >= poses_.size()) {
    throwInput("synthetic world: frame " + std::to_string(frame) + " is out of range; it has " +
               std::to_string(poses_.size()) + " frames");
  }
  using namespace synth_detail;
  const World& w = *world_;
  const GridMap& map = w.map;
  const Pose2& pose = poses_[frame];
  const int width = options_.width, height = options_.height;

  Rng shake_rng(mixSeed(options_.seed, 5, frame));
  double shift_x = shake_rng.normal() * options_.shake_px;
  double shift_y = shake_rng.normal() * options_.shake_px;
  double roll_deg = shake_rng.normal() * options_.shake_roll_deg;
  const double cx = width / 2.0 + shift_x, cy = height / 2.0 + shift_y;
  const double f = (width / 2.0) / std::tan(options_.fov_deg * kPi / 360.0);
  auto fog = [](double d) { return 0.3 + 0.7 / (1.0 + (d / kFogDistance) * (d / kFogDistance)); };

  // Ceiling shade and floor distance depend on the row only.
  std::vector<double> row_dist(height), row_fog(height);
  for (int r = 0; r < height; ++r) {
    double dy = r + 0.5 - cy;
    double d =
        dy > 0 ? f * kCameraHeight / dy : (dy < 0 ? f * (kWallHeight - kCameraHeight) / -dy : 1e9);
    row_dist[r] = d;
    row_fog[r] = fog(d);
  }

  // With roll the ray caster draws into a per-thread canvas that is then
  // rotated into the returned image, saving an allocation per frame.
  thread_local cv::Mat canvas;
  cv::Mat image;
  if (roll_deg != 0.0) {
    canvas.create(height, width, CV_8UC3);
    image = canvas;
  } else {
    image.create(height, width, CV_8UC3);
  }
  const double fwd_x = std::cos(pose.theta), fwd_y = std::sin(pose.theta);
  const double gx = (pose.x - map.x0) / map.cell, gy = (pose.y - map.y0) / map.cell;
  const size_t step = image.step[0];
  uint8_t* data = image.data;
  for (int c = 0; c < width; ++c) {
    // Ray with unit forward component, so the DDA parameter is the depth.
    const double k = (c + 0.5 - cx) / f;
    const double dir_x = fwd_x + fwd_y * k, dir_y = fwd_y - fwd_x * k;
    int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
    const double delta_x = dir_x == 0 ? 1e30 : std::abs(map.cell / dir_x);
    const double delta_y = dir_y == 0 ? 1e30 : std::abs(map.cell / dir_y);
    const int step_x = dir_x < 0 ? -1 : 1, step_y = dir_y < 0 ? -1 : 1;
    double side_x = (dir_x < 0 ? gx - ix : ix + 1.0 - gx) * delta_x;
    double side_y = (dir_y < 0 ? gy - iy : iy + 1.0 - gy) * delta_y;
    bool x_side = false;
    for (int guard = 0; guard < 4 * (map.nx + map.ny) && !map.isSolid(ix, iy); ++guard) {
      if (side_x < side_y) {
        side_x += delta_x;
        ix += step_x;
        x_side = true;
      } else {
        side_y += delta_y;
        iy += step_y;
        x_side = false;
      }
    }
    double depth = std::max(1e-3, x_side ? side_x - delta_x : side_y - delta_y);
    int face = x_side ? (step_x > 0 ? kWest : kEast) : (step_y > 0 ? kSouth : kNorth);
    const WallTexture* tex = nullptr;
    const uint8_t* texel_col = nullptr;
    if (ix >= 0 && iy >= 0 && ix < map.nx && iy < map.ny) {
      int32_t seg = map.face_segment[(static_cast<size_t>(iy) * map.nx + ix) * 4 + face];
      if (seg >= 0) {
        tex = &w.textures[w.segment_texture[seg]];
        // Position along the wall in cells, then within the segment in metres.
        double along = x_side ? gy + depth * dir_y / map.cell : gx + depth * dir_x / map.cell;
        double local = along - std::floor(along / map.segment_cells) * map.segment_cells;
        double u = local / map.segment_cells;
        if (face == kWest || face == kNorth) u = 1.0 - u;  // left to right as seen
        int tc = std::clamp(static_cast<int>(u * tex->cols), 0, tex->cols - 1);
        texel_col = tex->column(tc);
      }
    }
    const double shade = fog(depth) * (x_side ? 0.8 : 1.0);
    const double top = cy - f * (kWallHeight - kCameraHeight) / depth;
    const double bottom = cy + f * kCameraHeight / depth;
    const double v_scale = tex ? tex->rows / (bottom - top) : 0.0;
    uint8_t* px = data + static_cast<size_t>(c) * 3;
    for (int r = 0; r < height; ++r, px += step) {
      const double y = r + 0.5;
      if (y < top) {  // ceiling: plain, darkening with distance
        double s = row_fog[r];
        px[0] = static_cast<uint8_t>(215 * s);
        px[1] = static_cast<uint8_t>(210 * s);
        px[2] = static_cast<uint8_t>(205 * s);
      } else if (y < bottom) {
        if (texel_col) {
          int tr = std::min(tex->rows - 1, static_cast<int>((y - top) * v_scale));
          const uint8_t* t = texel_col + tr * 3;
          px[0] = static_cast<uint8_t>(t[0] * shade);
          px[1] = static_cast<uint8_t>(t[1] * shade);
          px[2] = static_cast<uint8_t>(t[2] * shade);
        } else {
          px[0] = px[1] = px[2] = static_cast<uint8_t>(128 * shade);
        }
      } else {  // floor: half-metre tiles in two tones
        double d = row_dist[r];
        double fx = pose.x + d * dir_x, fy = pose.y + d * dir_y;
        bool dark = ((static_cast<int64_t>(std::floor(fx * 2.0)) +
                      static_cast<int64_t>(std::floor(fy * 2.0))) &
                     1) != 0;
        double s = row_fog[r] * (dark ? 0.8 : 1.0);
        px[0] = static_cast<uint8_t>(100 * s);
        px[1] = static_cast<uint8_t>(120 * s);
        px[2] = static_cast<uint8_t>(140 * s);
      }
    }
  }

  if (roll_deg != 0.0) image = rotateAbout(canvas, cx, cy, roll_deg * kPi / 180.0);

  const bool photometric =
      laps_[frame] > 0 && (options_.lap_gain != 1.0 || options_.lap_gamma != 1.0);
  const bool noisy = options_.noise_sigma > 0.0;
  if (!photometric && !noisy) return image;
  // Fixed point with 4 fractional bits: integer work keeps this pass cheap.
  std::array<int32_t, 256> lut;
  for (int v = 0; v < 256; ++v) {
    double out =
        photometric ? 255.0 * options_.lap_gain * std::pow(v / 255.0, options_.lap_gamma) : v;
    lut[v] = static_cast<int32_t>(std::lround(std::min(out, 4096.0) * 16.0)) + 8;  // + 0.5 rounds
  }
  std::vector<int32_t> noise(noisy ? kNoiseTableSize : 0);
  for (size_t i = 0; i < noise.size(); ++i) {
    noise[i] = static_cast<int32_t>(std::lround(options_.noise_sigma * w.unit_noise[i] * 16.0));
  }
  Rng noise_rng(mixSeed(options_.seed, 6, frame));
  for (int r = 0; r < height; ++r) {
    uint8_t* p = image.ptr<uint8_t>(r);
    const int n = width * 3;
    if (!noisy) {
      for (int i = 0; i < n; ++i) p[i] = static_cast<uint8_t>(std::min(255, lut[p[i]] >> 4));
      continue;
    }
    for (int i = 0; i < n;) {
      uint64_t bits = noise_rng.next();  // five 12-bit table indices
      for (int k = 0; k < 5 && i < n; ++k, ++i, bits >>= 12) {
        int32_t v = (lut[p[i]] + noise[bits & (kNoiseTableSize - 1)]) >> 4;
        p[i] = static_cast<uint8_t>(std::clamp(v, 0, 255));
      }
    }
  }
  return image;
}

namespace {

std::string frameStem(size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu", i);
  return name;
}

class SyntheticSequence : public Sequence {
 public:
  explicit SyntheticSequence(SyntheticWorld world) : world_(std::move(world)) {}
  size_t size() const override { return world_.size(); }
  cv::Mat frame(size_t i) override { return world_.render(i); }
  std::string frameName(size_t i) const override { return frameStem(i); }
  std::string source() const override {
    return "synthetic " + optionsToJson(world_.options()).dump();
  }

 private:
  SyntheticWorld world_;
};

}  // namespace

std::unique_ptr<Sequence> openSynthetic(const SynthOptions& options) {
  return openSynthetic(SyntheticWorld(options));
}

std::unique_ptr<Sequence> openSynthetic(SyntheticWorld world) {
  return std::make_unique<SyntheticSequence>(std::move(world));
}

void writeSyntheticDataset(const SyntheticWorld& world, const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throwOutput(dir.string() + ": output folder does not exist");
  }
  for (size_t i = 0; i < world.size(); ++i) {
    std::filesystem::path path = dir / (frameStem(i) + ".png");
    std::vector<uchar> png;
    if (!cv::imencode(".png", world.render(i), png)) throwOutput(path.string() + ": cannot encode PNG");
    writeFileAtomic(path, std::string(png.begin(), png.end()));
  }
  std::string csv = "frame,x,y,theta\n";
  char line[128];
  for (size_t i = 0; i < world.size(); ++i) {
    const Pose2& p = world.poses()[i];
    std::snprintf(line, sizeof line, "%zu,%.9g,%.9g,%.9g\n", i, p.x, p.y, p.theta);
    csv += line;
  }
  writeFileAtomic(dir / "poses.csv", csv);
}

}  // namespace ratvision::datasets
