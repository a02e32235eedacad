// Drift of the scanline visual odometry on the synthetic world, with and
// without camera shake and Kyprou's vertical alignment: the path integrated
// from the true start pose against the ground-truth poses. Prints markdown
// tables (docs/odometry.md). A plain main, not Google Benchmark.
//   odometry_drift [--vo JSON] [--seed S] [--calibration-seed S] [--seeds N]
// --vo overrides the visual odometry options chosen for the synthetic world
// (a vtrans_scaling or camera_fov_deg given there is used as given, not
// calibrated); --seeds sets how many worlds the last table averages over.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/options.h"
#include "datasets/synthetic_world.h"
#include "eval/trajectory.h"
#include "odometry/odometry_sources.h"
#include "odometry/visual_odometry.h"

namespace {

using namespace ratvision;
using odometry::OdometryStep;
using odometry::VisualOdometry;
using odometry::VisualOdometryOptions;
constexpr double kDeg = 180.0 / std::numbers::pi;

// The settings for the synthetic world (docs/odometry.md says why): the
// rotation crop above the horizon in the middle half of the width (the far
// end of the corridor more than its side walls), the translation crop on
// the floor, both
// 10 rows clear of the image edges for the vertical alignment, and shifts up
// to 59 columns because the corners turn 31 to 42 columns a frame.
Json syntheticSettings() {
  return Json{{"vrot_image_x_min", 80},
              {"vrot_image_x_max", 240},
              {"vrot_image_y_min", 60},
              {"vrot_image_y_max", 120},
              {"vtrans_image_y_min", 140},
              {"vtrans_image_y_max", 230},
              {"vrot_max_shift", 60},
              {"camera_fov_deg", 75.0},
              {"camera_hz", 10.0},
              {"vtrans_max", 20.0}};
}

struct Run {
  std::vector<OdometryStep> steps;
  std::vector<odometry::VisualOdometryDetail> details;
  double ms_per_frame = 0;
};

Run runVisual(const datasets::SyntheticWorld& world, const VisualOdometryOptions& o) {
  VisualOdometry vo(o);
  Run run;
  double seconds = 0;
  for (size_t f = 0; f < world.size(); ++f) {
    const cv::Mat image = world.render(f);
    const auto t0 = std::chrono::steady_clock::now();
    run.steps.push_back(vo.step(image));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.details.push_back(vo.lastDetail());
  }
  run.ms_per_frame = 1e3 * seconds / static_cast<double>(world.size());
  return run;
}

// Kyprou's calibration (section 3.2.2.1) in OpenRatSLAM's units, on a world
// of its own: vtrans_scaling = true mean speed / mean profile difference
// (eq. 3.20), and the rotation gain sigma, here camera_fov_deg, scaled by
// the least-squares slope of true on estimated turn rates.
void calibrate(const datasets::SynthOptions& synth,
               VisualOdometryOptions& o,
               bool scaling,
               bool fov) {
  datasets::SyntheticWorld world(synth);
  VisualOdometryOptions c = o;
  c.vtrans_scaling = 1.0;
  c.vtrans_max = 1e12;
  const Run run = runVisual(world, c);
  const std::vector<OdometryStep> exact = odometry::syntheticOdometry(world, o.camera_hz);
  double diff = 0, sxy = 0, syy = 0;
  for (size_t f = 1; f < run.steps.size(); ++f) {
    diff += run.steps[f].vtrans;
    sxy += run.steps[f].vrot * exact[f].vrot;
    syy += run.steps[f].vrot * run.steps[f].vrot;
  }
  diff /= static_cast<double>(run.steps.size() - 1);
  if (scaling) o.vtrans_scaling = synth.speed * o.camera_hz / diff;
  if (fov) o.camera_fov_deg *= sxy / syy;
}

struct Row {
  std::string odometry, world;
  std::vector<double> lap_end_error;  // metres, per lap, unaligned (integrated from the true start)
  std::vector<double> lap_length_ratio;  // integrated path length / true length, per lap
  double heading_error_deg = 0;          // at the last frame, unaligned
  double turn_rms_deg = 0;               // RMS error of the turn per frame, degrees
  double speed_rms = 0;                  // RMS error of the speed per frame over the true speed
  double ate_rmse = 0, ate_max = 0;      // after similarity alignment, metres
  double ms_per_frame = -1;
  int at_limit = -1;            // frames whose rotation shift is the largest searched
  double vertical[2] = {0, 0};  // mean |vertical shift| of the rotation and translation crops, rows
};

Row evaluate(const datasets::SyntheticWorld& world,
             const std::vector<OdometryStep>& steps,
             double hz) {
  const auto& truth = world.poses();
  const std::vector<Pose2> path = odometry::integrate(steps, 1.0 / hz, truth.front());
  const std::vector<OdometryStep> exact = odometry::fromPoses(truth, 1.0 / hz);
  Row row;
  double est_len = 0, true_len = 0, turn2 = 0, speed2 = 0;
  for (size_t f = 1; f < truth.size(); ++f) {
    est_len += std::abs(steps[f].vtrans) / hz;
    true_len += std::hypot(truth[f].x - truth[f - 1].x, truth[f].y - truth[f - 1].y);
    turn2 += std::pow((steps[f].vrot - exact[f].vrot) / hz * kDeg, 2);
    speed2 += std::pow((steps[f].vtrans - exact[f].vtrans) / exact[f].vtrans, 2);
    if (f + 1 == truth.size() || world.lapOf(f + 1) != world.lapOf(f)) {
      row.lap_end_error.push_back(std::hypot(path[f].x - truth[f].x, path[f].y - truth[f].y));
      row.lap_length_ratio.push_back(est_len / true_len);
      est_len = true_len = 0;
    }
  }
  row.turn_rms_deg = std::sqrt(turn2 / static_cast<double>(truth.size() - 1));
  row.speed_rms = std::sqrt(speed2 / static_cast<double>(truth.size() - 1));
  row.heading_error_deg = odometry::wrapAngle(path.back().theta - truth.back().theta) * kDeg;
  const eval::TrajectoryError ate = eval::absoluteTrajectoryError(path, truth);
  row.ate_rmse = ate.rmse;
  row.ate_max = ate.max;
  return row;
}

std::string list(const std::vector<double>& v, const char* format) {
  std::string s;
  for (double x : v) {
    char b[32];
    std::snprintf(b, sizeof b, format, x);
    s += (s.empty() ? "" : ", ") + std::string(b);
  }
  return s;
}

void printTable(const char* first_column, const std::vector<Row>& rows) {
  std::printf(
      "| odometry | %s | end error per lap (m) | length ratio per lap | final heading error (deg) "
      "| "
      "turn RMS error (deg/frame) | speed RMS error (%%) | ATE RMSE (m) | ATE max (m) | "
      "turns at the shift limit | mean abs vertical shift, vrot / vtrans crop (rows) | ms/frame "
      "|\n",
      first_column);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    char ms[32] = "-", limit[32] = "-", vertical[64] = "-";
    if (r.ms_per_frame >= 0) std::snprintf(ms, sizeof ms, "%.3f", r.ms_per_frame);
    if (r.at_limit >= 0) std::snprintf(limit, sizeof limit, "%d", r.at_limit);
    if (r.vertical[0] + r.vertical[1] > 0) {
      std::snprintf(vertical, sizeof vertical, "%.1f / %.1f", r.vertical[0], r.vertical[1]);
    }
    std::printf("| %s | %s | %s | %s | %.1f | %.2f | %.0f | %.2f | %.2f | %s | %s | %s |\n",
                r.odometry.c_str(),
                r.world.c_str(),
                list(r.lap_end_error, "%.2f").c_str(),
                list(r.lap_length_ratio, "%.3f").c_str(),
                r.heading_error_deg,
                r.turn_rms_deg,
                100 * r.speed_rms,
                r.ate_rmse,
                r.ate_max,
                limit,
                vertical,
                ms);
  }
  std::printf("\n");
}

Row visualRow(const datasets::SynthOptions& synth,
              const VisualOdometryOptions& o,
              std::string name,
              std::string world_text) {
  datasets::SyntheticWorld world(synth);
  const Run r = runVisual(world, o);
  Row row = evaluate(world, r.steps, o.camera_hz);
  row.odometry = std::move(name);
  row.world = std::move(world_text);
  row.ms_per_frame = r.ms_per_frame;
  row.at_limit = 0;
  for (const auto& d : r.details) {
    row.at_limit += std::abs(d.vrot_shift) == o.vrot_max_shift - 1;
    row.vertical[0] += std::abs(d.vrot_vertical) / static_cast<double>(r.details.size());
    row.vertical[1] += std::abs(d.vtrans_vertical) / static_cast<double>(r.details.size());
  }
  return row;
}

int run(int argc, char** argv) {
  Json overrides = Json::object();
  uint64_t calibration_seed = 2, seed = 1;
  int seeds = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throwConfig("odometry_drift: " + a + " needs a value");
    const std::string value = argv[++i];
    if (a == "--vo") {
      overrides = Json::parse(value);
    } else if (a == "--calibration-seed") {
      calibration_seed = std::stoull(value);
    } else if (a == "--seed") {
      seed = std::stoull(value);
    } else if (a == "--seeds") {
      seeds = std::stoi(value);
    } else {
      throwConfig("odometry_drift: unknown argument " + a);
    }
  }
  Json settings = syntheticSettings();
  settings.update(overrides);
  const auto given = optionsFromJson<VisualOdometryOptions>(settings, "odometry_drift --vo");
  datasets::SynthOptions calib;
  calib.seed = calibration_seed;
  calib.laps = 1;
  // Each configuration is calibrated as it runs (Kyprou calibrated his whole pipeline).
  const bool fit_scaling = !overrides.contains("vtrans_scaling");
  const bool fit_fov = !overrides.contains("camera_fov_deg");
  auto calibrated = [&](VisualOdometryOptions o, bool fov) {
    calibrate(calib, o, fit_scaling, fov && fit_fov);
    return o;
  };
  VisualOdometryOptions base = calibrated(given, true);
  struct Variant {
    std::string name;
    VisualOdometryOptions options;
  };
  std::vector<Variant> variants{{"visual", base}};
  for (const char* reference : {"aligned", "configured"}) {
    VisualOdometryOptions o = given;
    o.vertical_align = true;
    o.vertical_reference = reference;
    variants.push_back({std::string("visual, vertical_align, ") + reference, calibrated(o, true)});
  }
  std::printf("Visual odometry options: %s\n", optionsToJson(base).dump().c_str());
  for (size_t i = 1; i < variants.size(); ++i) {
    std::printf("%s: vtrans_scaling %.4g, camera_fov_deg %.4g\n",
                variants[i].name.c_str(),
                variants[i].options.vtrans_scaling,
                variants[i].options.camera_fov_deg);
  }
  std::printf(
      "(vtrans_scaling and camera_fov_deg calibrated per configuration on lap 1 of the world "
      "with seed %llu, no shake, unless given)\n\n",
      static_cast<unsigned long long>(calibration_seed));

  datasets::SynthOptions world_options;
  world_options.seed = seed;
  std::printf(
      "Table 1: default synthetic world (seed %llu, 2 laps of 444 frames, 53.25 m each)\n\n",
      static_cast<unsigned long long>(seed));
  std::vector<Row> rows;
  {
    datasets::SyntheticWorld world(world_options);
    Row exact = evaluate(world, odometry::syntheticOdometry(world, base.camera_hz), base.camera_hz);
    exact.odometry = "exact (poses differentiated)";
    exact.world = "none";
    rows.push_back(exact);
    odometry::OdometryNoiseOptions noise;
    noise.vtrans_sigma = 0.1;
    noise.vrot_sigma = 0.05;
    Row noisy =
        evaluate(world,
                 odometry::addNoise(odometry::syntheticOdometry(world, base.camera_hz), noise),
                 base.camera_hz);
    noisy.odometry = "exact + noise 0.1 m/s, 0.05 rad/s";
    noisy.world = "none";
    rows.push_back(noisy);
  }
  struct Shake {
    double px, roll_deg;
    const char* text;
  };
  for (const Shake& s : {Shake{0, 0, "none"},
                         Shake{1, 0, "1 px"},
                         Shake{2, 0, "2 px"},
                         Shake{2, 1, "2 px, roll 1 deg"},
                         Shake{4, 0, "4 px"}}) {
    datasets::SynthOptions synth = world_options;
    synth.shake_px = s.px;
    synth.shake_roll_deg = s.roll_deg;
    for (const Variant& v : variants) rows.push_back(visualRow(synth, v.options, v.name, s.text));
  }
  printTable("shake", rows);

  std::printf("Table 2: where the drift comes from (seed %llu, no shake); one change per row\n\n",
              static_cast<unsigned long long>(seed));
  rows.clear();
  rows.push_back(visualRow(world_options, base, "visual", "as table 1"));
  std::string worst;
  {
    // The two halves of the visual odometry apart: each with the other half exact.
    datasets::SyntheticWorld world(world_options);
    const std::vector<OdometryStep> visual = runVisual(world, base).steps;
    const std::vector<OdometryStep> exact = odometry::syntheticOdometry(world, base.camera_hz);
    // The frames that weigh most in the turn RMS error.
    std::vector<size_t> order(exact.size());
    for (size_t f = 0; f < order.size(); ++f) order[f] = f;
    auto err2 = [&](size_t f) { return std::pow(visual[f].vrot - exact[f].vrot, 2); };
    double total = 0;
    for (size_t f = 0; f < order.size(); ++f) total += err2(f);
    std::partial_sort(order.begin(), order.begin() + 3, order.end(), [&](size_t a, size_t b) {
      return err2(a) > err2(b);
    });
    for (size_t i = 0; i < 3; ++i) {
      const size_t f = order[i];
      char b[160];
      std::snprintf(b,
                    sizeof b,
                    "| %zu | %.2f | %.2f | %.1f | %.2f |\n",
                    f,
                    exact[f].vrot / base.camera_hz * kDeg,
                    visual[f].vrot / base.camera_hz * kDeg,
                    visual[f].vtrans,
                    err2(f) / total);
      worst += b;
    }
    std::vector<OdometryStep> turn_only = exact, speed_only = exact;
    for (size_t f = 0; f < exact.size(); ++f) {
      turn_only[f].vrot = visual[f].vrot;
      speed_only[f].vtrans = visual[f].vtrans;
    }
    Row t = evaluate(world, turn_only, base.camera_hz);
    t.odometry = "visual turn rate, exact speed";
    t.world = "as table 1";
    rows.push_back(t);
    Row v = evaluate(world, speed_only, base.camera_hz);
    v.odometry = "visual speed, exact turn rate";
    v.world = "as table 1";
    rows.push_back(v);
  }
  rows.push_back(visualRow(world_options,
                           calibrated(given, false),
                           "visual, camera_fov_deg " +
                               detail::shortDump(Json(given.camera_fov_deg)) + " (not calibrated)",
                           "as table 1"));
  {
    VisualOdometryOptions o = given;
    o.vrot_max_shift = 40;
    rows.push_back(visualRow(world_options,
                             calibrated(o, true),
                             "visual, vrot_max_shift 40 (OpenRatSLAM)",
                             "as table 1"));
  }
  for (int db : {3, 5}) {
    VisualOdometryOptions o = given;
    o.horizontal_deadband_px = db;
    rows.push_back(visualRow(world_options,
                             calibrated(o, true),
                             "visual, horizontal_deadband_px " + std::to_string(db),
                             "as table 1"));
  }
  {
    datasets::SynthOptions w = world_options;
    w.lap_gain = 1.0;
    rows.push_back(visualRow(w, base, "visual", "lap_gain 1 (lap 2 not darker)"));
    w = world_options;
    w.heading_jitter_deg = 0.0;
    rows.push_back(visualRow(w, base, "visual", "heading_jitter_deg 0"));
    w = world_options;
    w.corridor_width = 4.0;
    w.loop_width = 16.0;
    w.loop_height = 12.0;
    w.turn_radius = 1.6;
    rows.push_back(visualRow(w, base, "visual", "corridors 4 m wide, loops 16 x 12 m"));
  }
  printTable("world", rows);
  std::printf(
      "The three frames with the largest turn error of the first row, and their share of its "
      "squared "
      "error:\n\n| frame | true turn (deg) | read turn (deg) | read speed (m/s) | share |\n"
      "|---|---|---|---|---|\n%s\n",
      worst.c_str());

  std::printf("Table 3: the same settings on %d worlds (seeds 1..%d, no shake)\n\n", seeds, seeds);
  rows.clear();
  for (int s = 1; s <= seeds; ++s) {
    datasets::SynthOptions w;
    w.seed = static_cast<uint64_t>(s);
    for (const Variant& v : variants) {
      rows.push_back(visualRow(w, v.options, v.name, "seed " + std::to_string(s)));
    }
  }
  printTable("world", rows);

  // The rotation read on straights where the camera does not turn at all
  // (heading_jitter_deg 0): with the whole width, the side walls' outward
  // flow under forward motion; with the centre columns, mostly the far end.
  std::printf(
      "Table 4: column shift of the rotation crop on straights with no turn at all "
      "(heading_jitter_deg 0, "
      "no shake); the true shift is 0\n\n");
  std::printf(
      "| world | frames | whole width: mean shift (px) | mean abs shift (px) | columns 80-240: "
      "mean shift "
      "(px) | mean abs shift (px) |\n|---|---|---|---|---|---|\n");
  for (int s = 1; s <= std::max(seeds, 1); ++s) {
    for (bool wide : {false, true}) {
      if (wide && s > 1) continue;
      datasets::SynthOptions w;
      w.seed = static_cast<uint64_t>(s);
      w.heading_jitter_deg = 0.0;
      if (wide) {
        w.corridor_width = 4.0;
        w.loop_width = 16.0;
        w.loop_height = 12.0;
        w.turn_radius = 1.6;
      }
      datasets::SyntheticWorld world(w);
      const std::vector<OdometryStep> exact = odometry::syntheticOdometry(world, base.camera_hz);
      VisualOdometryOptions full = base, centre = base;
      full.vrot_image_x_min = 0;
      full.vrot_image_x_max = -1;
      centre.vrot_image_x_min = 80;
      centre.vrot_image_x_max = 240;
      VisualOdometry full_vo(full), centre_vo(centre);
      int n = 0;
      double sum[2] = {0, 0}, abs_sum[2] = {0, 0};
      for (size_t f = 0; f < world.size(); ++f) {
        const cv::Mat image = world.render(f);
        full_vo.step(image);
        centre_vo.step(image);
        if (f == 0 || std::abs(exact[f].vrot) > 1e-9) continue;
        ++n;
        const int a = full_vo.lastDetail().vrot_shift, b = centre_vo.lastDetail().vrot_shift;
        sum[0] += a;
        abs_sum[0] += std::abs(a);
        sum[1] += b;
        abs_sum[1] += std::abs(b);
      }
      std::printf("| seed %d%s | %d | %.2f | %.2f | %.2f | %.2f |\n",
                  s,
                  wide ? ", corridors 4 m wide" : "",
                  n,
                  sum[0] / n,
                  abs_sum[0] / n,
                  sum[1] / n,
                  abs_sum[1] / n);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "odometry_drift: %s\n", e.what());
    return 1;
  }
}
