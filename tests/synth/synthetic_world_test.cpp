#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/options.h"
#include "datasets/ground_truth.h"
#include "datasets/synthetic_world.h"

namespace ratvision::datasets {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

double angleDiff(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

double dist(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

size_t firstFrameOfLap(const SyntheticWorld& world, size_t lap);

// The lap-0 pose nearest to frame i of a later lap among lap-0 frames with
// about the same index within the lap (a window keeps the two passes
// through a junction apart).
size_t nearestInFirstLap(const SyntheticWorld& world, size_t i) {
  size_t lap_start = firstFrameOfLap(world, world.lapOf(i));
  size_t lap1 = firstFrameOfLap(world, 1);
  size_t centre = std::min(i - lap_start, lap1 - 1);
  size_t lo = centre > 20 ? centre - 20 : 0, hi = std::min(lap1, centre + 21);
  const Pose2& p = world.poses()[i];
  size_t best = lo;
  for (size_t r = lo; r < hi; ++r) {
    if (dist(world.poses()[r], p) < dist(world.poses()[best], p)) best = r;
  }
  return best;
}

size_t firstFrameOfLap(const SyntheticWorld& world, size_t lap) {
  for (size_t i = 0; i < world.size(); ++i) {
    if (world.lapOf(i) == lap) return i;
  }
  return world.size();
}

SynthOptions quiet() {
  SynthOptions o;
  o.noise_sigma = 0.0;
  o.heading_jitter_deg = 0.0;
  o.lateral_offset = 0.0;
  return o;
}

TEST(SyntheticWorld, DefaultRunIsTwoLapsOfAboutFourHundredFiftyFrames) {
  SyntheticWorld world{SynthOptions{}};
  EXPECT_GE(world.size(), 800u);
  EXPECT_LE(world.size(), 1000u);
  ASSERT_EQ(world.poses().size(), world.size());
  EXPECT_EQ(world.lapOf(0), 0u);
  EXPECT_EQ(world.lapOf(world.size() - 1), 1u);
  for (size_t i = 1; i < world.size(); ++i) {
    ASSERT_GE(world.lapOf(i), world.lapOf(i - 1));
    ASSERT_LE(world.lapOf(i) - world.lapOf(i - 1), 1u);
  }
  size_t lap1 = firstFrameOfLap(world, 1);
  EXPECT_NEAR(static_cast<double>(lap1), world.lapLength() / 0.12, 2.0);
}

TEST(SyntheticWorld, LapLengthMatchesTheFloorPlan) {
  // Straights of 4W + 4H (figure of eight) or 2W + 4H (loop) minus, per
  // 90-degree corner, the 2r of straight an arc of length r*pi/2 replaces.
  SynthOptions o;
  double corner = 2.0 * o.turn_radius - o.turn_radius * kPi / 2.0;
  EXPECT_NEAR(SyntheticWorld(o).lapLength(), 4 * 8.0 + 4 * 6.0 - 8 * corner, 1e-9);
  o.layout = "loop";
  EXPECT_NEAR(SyntheticWorld(o).lapLength(), 2 * 8.0 + 4 * 6.0 - 4 * corner, 1e-9);
}

TEST(SyntheticWorld, ImagesAreBgrAtTheRequestedResolution) {
  SynthOptions o;
  o.width = 200;
  o.height = 90;
  SyntheticWorld world(o);
  cv::Mat image = world.render(3);
  EXPECT_EQ(image.cols, 200);
  EXPECT_EQ(image.rows, 90);
  EXPECT_EQ(image.type(), CV_8UC3);
  cv::Mat def = SyntheticWorld(SynthOptions{}).render(0);
  EXPECT_EQ(def.size(), cv::Size(320, 240));
  // Walls are coloured, not grey.
  std::vector<cv::Mat> ch;
  cv::split(def, ch);
  EXPECT_GT(cv::norm(ch[0], ch[2], cv::NORM_L1) / def.total(), 5.0);
  // Channel order is B, G, R: without noise, the top row is ceiling (BGR
  // 215, 210, 205 times the fog factor) and the bottom row is floor tiles
  // (BGR 100, 120, 140 times fog and tile shade), so blue leads at the top
  // and red at the bottom, in the ratios of those base colours (truncation
  // to integers moves each ratio by less than 1/100 here). The middle
  // columns of frame 0 look down the corridor, so their top row is ceiling.
  const cv::Mat clean = SyntheticWorld(quiet()).render(0);
  for (int c = clean.cols / 2 - 20; c <= clean.cols / 2 + 20; c += 5) {
    const cv::Vec3b top = clean.at<cv::Vec3b>(0, c), bottom = clean.at<cv::Vec3b>(clean.rows - 1, c);
    ASSERT_GT(top[0], top[1]) << "column " << c;
    ASSERT_GT(top[1], top[2]) << "column " << c;
    EXPECT_NEAR(static_cast<double>(top[0]) / top[2], 215.0 / 205.0, 0.01) << "column " << c;
    ASSERT_LT(bottom[0], bottom[1]) << "column " << c;
    ASSERT_LT(bottom[1], bottom[2]) << "column " << c;
    EXPECT_NEAR(static_cast<double>(bottom[2]) / bottom[0], 140.0 / 100.0, 0.02) << "column " << c;
  }
}

TEST(SyntheticWorld, SameSeedGivesSameBytesInAnyRenderOrder) {
  SynthOptions o;
  o.shake_px = 1.5;
  o.shake_roll_deg = 1.0;
  SyntheticWorld a(o), b(o);
  std::vector<size_t> frames{0, 5, 300, 600, a.size() - 1};
  std::vector<cv::Mat> forward, backward(frames.size());
  for (size_t f : frames) forward.push_back(a.render(f));
  for (size_t i = frames.size(); i-- > 0;) backward[i] = b.render(frames[i]);
  std::vector<cv::Mat> threaded(frames.size());
  std::vector<std::thread> threads;
  for (size_t i = 0; i < frames.size(); ++i) {
    threads.emplace_back([&, i] { threaded[i] = a.render(frames[i]); });
  }
  for (auto& t : threads) t.join();
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(sameBytes(forward[i], backward[i])) << "frame " << frames[i];
    EXPECT_TRUE(sameBytes(forward[i], threaded[i])) << "frame " << frames[i];
  }
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.poses()[i].x, b.poses()[i].x);
    ASSERT_EQ(a.poses()[i].theta, b.poses()[i].theta);
  }
}

TEST(SyntheticWorld, DifferentSeedGivesDifferentWorld) {
  SynthOptions o;
  SyntheticWorld a(o);
  o.seed = 2;
  SyntheticWorld b(o);
  cv::Mat fa = a.render(0), fb = b.render(0);
  EXPECT_GT(cv::norm(fa, fb, cv::NORM_L1) / fa.total() / 3.0, 10.0);
}

TEST(SyntheticWorld, NoiseHasTheRequestedSigma) {
  SynthOptions o = quiet();
  SyntheticWorld clean(o);
  o.noise_sigma = 6.0;
  SyntheticWorld noisy(o);
  double sum = 0.0, sq = 0.0;
  size_t n = 0;
  for (size_t f : {10u, 200u}) {
    cv::Mat a = clean.render(f), b = noisy.render(f);
    for (int r = 0; r < a.rows; ++r) {
      for (int i = 0; i < a.cols * 3; ++i) {
        int v = a.ptr(r)[i];
        if (v < 30 || v > 225) continue;  // away from clipping
        double d = b.ptr(r)[i] - v;
        sum += d;
        sq += d * d;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 100000u);
  double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(std::sqrt(sq / n - mean * mean), 6.0, 0.2);  // rounding adds 1/12 variance
}

TEST(SyntheticWorld, RouteIsClosedAndDrivenAtConstantSpeed) {
  SynthOptions o;
  SyntheticWorld world(o);
  const auto& p = world.poses();
  double last_offset = std::abs(lapLateralOffset(o, o.laps - 1));
  EXPECT_LE(dist(p.back(), p.front()), o.speed + last_offset + 1e-6);
  EXPECT_GE(dist(p.back(), p.front()), last_offset - o.speed);
  for (size_t i = 1; i < p.size(); ++i) {
    double step = dist(p[i], p[i - 1]);
    ASSERT_NEAR(step, o.speed, 0.05 * o.speed) << "frame " << i;
  }
  for (const char* layout : {"figure_eight", "loop"}) {
    SynthOptions c = quiet();
    c.layout = layout;
    SyntheticWorld centred(c);
    const auto& q = centred.poses();
    EXPECT_LE(dist(q.back(), q.front()), o.speed + 1e-9) << layout;
    EXPECT_LT(angleDiff(q.back().theta, q.front().theta), 1e-6) << layout;
    for (size_t i = 1; i < q.size(); ++i) {
      ASSERT_NEAR(dist(q[i], q[i - 1]), o.speed, 0.01 * o.speed) << layout << " frame " << i;
    }
  }
}

TEST(SyntheticWorld, HeadingFollowsTheRouteWithinTheJitter) {
  SynthOptions o;
  o.heading_jitter_deg = 4.0;
  SyntheticWorld world(o);
  o.heading_jitter_deg = 0.0;
  SyntheticWorld straight(o);
  ASSERT_EQ(world.size(), straight.size());
  double max_jitter = 0.0;
  for (size_t i = 1; i + 1 < world.size(); ++i) {
    const Pose2& a = straight.poses()[i - 1];
    const Pose2& b = straight.poses()[i + 1];
    // A central difference is off by up to ~speed / radius / 3 where a
    // straight meets an arc.
    double travel = std::atan2(b.y - a.y, b.x - a.x);
    ASSERT_LT(angleDiff(straight.poses()[i].theta, travel), 0.06) << "frame " << i;
    // Jitter turns the camera and leaves the path alone.
    ASSERT_EQ(world.poses()[i].x, straight.poses()[i].x);
    max_jitter = std::max(max_jitter, angleDiff(world.poses()[i].theta, straight.poses()[i].theta));
  }
  EXPECT_LE(max_jitter, 4.0 * kPi / 180.0 + 1e-9);
  EXPECT_GE(max_jitter, 2.0 * kPi / 180.0);  // the jitter is actually there
}

TEST(SyntheticWorld, LaterLapsRevisitTheFirstWithinTheLateralOffset) {
  SynthOptions o;
  SyntheticWorld world(o);
  size_t start = firstFrameOfLap(world, 1);
  ASSERT_LT(start, world.size());
  double jitter = 2.0 * o.heading_jitter_deg * kPi / 180.0;
  for (size_t i = start; i < world.size(); ++i) {
    const Pose2& p = world.poses()[i];
    const Pose2& near = world.poses()[nearestInFirstLap(world, i)];
    ASSERT_LE(dist(p, near), o.lateral_offset + o.speed / 2 + 1e-6) << "frame " << i;
    ASSERT_LE(angleDiff(p.theta, near.theta), jitter + 10.0 * kPi / 180.0) << "frame " << i;
  }

  // Without jitter and offset the second lap retraces the first.
  SyntheticWorld centred(quiet());
  start = firstFrameOfLap(centred, 1);
  for (size_t i = start; i < centred.size(); ++i) {
    const Pose2& p = centred.poses()[i];
    ASSERT_LE(dist(p, centred.poses()[nearestInFirstLap(centred, i)]), o.speed / 2 + 1e-6);
  }

  // The offset is really applied: the typical distance is the offset.
  SynthOptions shifted = quiet();
  shifted.lateral_offset = 0.3;
  SyntheticWorld side(shifted);
  std::vector<double> d;
  for (size_t i = firstFrameOfLap(side, 1); i < side.size(); ++i) {
    d.push_back(dist(side.poses()[i], side.poses()[nearestInFirstLap(side, i)]));
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  EXPECT_NEAR(d[d.size() / 2], 0.3, 0.015);
}

TEST(SyntheticWorld, GroundTruthRevisitsFollowTheRoute) {
  SyntheticWorld world{SynthOptions{}};
  GroundTruth gt = revisitsFromPoses(world.poses(), 0.5, 50, 0.35);
  size_t lap1 = firstFrameOfLap(world, 1);
  for (size_t q = lap1; q < world.size(); ++q) {
    ASSERT_TRUE(gt.hasRefBefore(static_cast<uint32_t>(q), static_cast<uint32_t>(lap1)))
        << "frame " << q;
  }
  // 26.6 m into lap 1 the figure of eight is back in the middle corridor
  // where it started; 12 m in it is in the upper loop, seen once so far.
  ASSERT_FALSE(gt.refsOf(222).empty());
  EXPECT_LT(gt.refsOf(222).front(), 10u);
  EXPECT_TRUE(gt.refsOf(100).empty());
}

TEST(SyntheticWorld, LapGainAndGammaApplyToLaterLapsOnly) {
  SynthOptions o = quiet();
  o.lap_gain = 1.0;
  SyntheticWorld plain(o);
  o.lap_gain = 0.8;
  SyntheticWorld dim(o);
  o.lap_gain = 1.0;
  o.lap_gamma = 2.0;
  SyntheticWorld gamma(o);
  size_t lap1 = firstFrameOfLap(plain, 1);
  EXPECT_TRUE(sameBytes(plain.render(lap1 - 1), dim.render(lap1 - 1)));
  EXPECT_TRUE(sameBytes(plain.render(lap1 - 1), gamma.render(lap1 - 1)));
  for (size_t f : {lap1, lap1 + 150}) {
    cv::Mat a = plain.render(f), b = dim.render(f), g = gamma.render(f);
    EXPECT_NEAR(cv::mean(b)[0] / cv::mean(a)[0], 0.8, 0.01);
    int worst_gain = 0, worst_gamma = 0;
    for (int r = 0; r < a.rows; ++r) {
      for (int i = 0; i < a.cols * 3; ++i) {
        double v = a.ptr(r)[i];
        worst_gain =
            std::max(worst_gain, std::abs(b.ptr(r)[i] - static_cast<int>(std::lround(0.8 * v))));
        int want = static_cast<int>(std::lround(255.0 * std::pow(v / 255.0, 2.0)));
        worst_gamma = std::max(worst_gamma, std::abs(g.ptr(r)[i] - want));
      }
    }
    EXPECT_LE(worst_gain, 1);
    EXPECT_LE(worst_gamma, 1);
  }

  // With the defaults, revisited places look about lap_gain as bright.
  SynthOptions def;
  SyntheticWorld world(def);
  double ratio = 0.0;
  int n = 0;
  for (size_t f = firstFrameOfLap(world, 1); f < world.size(); f += 37, ++n) {
    size_t ref = nearestInFirstLap(world, f);
    ratio += cv::mean(world.render(f))[0] / cv::mean(world.render(ref))[0];
  }
  EXPECT_NEAR(ratio / n, def.lap_gain, 0.05);
}

TEST(SyntheticWorld, ShakeMovesTheImageByAboutShakePx) {
  SynthOptions o = quiet();
  SyntheticWorld still(o);
  o.shake_px = 2.0;
  SyntheticWorld shaky(o);
  double sq = 0.0;
  int n = 0;
  for (size_t f = 0; f < 400; f += 10, ++n) {
    cv::Mat a, b;
    cv::cvtColor(still.render(f), a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(shaky.render(f), b, cv::COLOR_BGR2GRAY);
    a.convertTo(a, CV_64F);
    b.convertTo(b, CV_64F);
    cv::Point2d shift = cv::phaseCorrelate(a, b);
    sq += shift.x * shift.x + shift.y * shift.y;
  }
  double rms_per_axis = std::sqrt(sq / n / 2.0);
  EXPECT_GT(rms_per_axis, 1.2);
  EXPECT_LT(rms_per_axis, 3.0);
}

TEST(SyntheticWorld, RollRotatesTheImageLikeWarpAffine) {
  SynthOptions o = quiet();
  o.width = 160;
  o.height = 120;
  SyntheticWorld still(o);
  o.shake_roll_deg = 2.0;
  SyntheticWorld rolled(o);
  auto error = [](const cv::Mat& reference, const cv::Mat& image, double angle) {
    cv::Mat m = cv::getRotationMatrix2D(
        cv::Point2f(reference.cols / 2.0f, reference.rows / 2.0f), angle, 1.0);
    cv::Mat warped;
    cv::warpAffine(reference, warped, m, reference.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return cv::norm(warped, image, cv::NORM_L1) / image.total() / 3.0;
  };
  double sq = 0.0;
  int n = 0;
  for (size_t f = 0; f < 400; f += 40, ++n) {
    cv::Mat a = still.render(f), b = rolled.render(f);
    double best_angle = 0.0, best = error(a, b, 0.0);
    for (double angle = -8.0; angle <= 8.0; angle += 0.25) {
      double e = error(a, b, angle);
      if (e < best) best = e, best_angle = angle;
    }
    double centre = best_angle;
    for (double angle = centre - 0.25; angle <= centre + 0.25; angle += 0.01) {
      double e = error(a, b, angle);
      if (e < best) best = e, best_angle = angle;
    }
    EXPECT_LT(best, 1.0) << "frame " << f;
    sq += best_angle * best_angle;
  }
  double rms = std::sqrt(sq / n);
  EXPECT_GT(rms, 0.8);
  EXPECT_LT(rms, 3.5);
}

TEST(SyntheticWorld, TexturesRepeatOnPurposeYetProfilesTellPlacesApart) {
  SynthOptions o;
  SyntheticWorld world(o);
  size_t segments = world.numWallSegments();
  ASSERT_GT(segments, 30u);
  EXPECT_EQ(world.numWallTextures(),
            segments - static_cast<size_t>(std::lround(o.repeat_fraction * (segments - 1))));
  o.repeat_fraction = 0.0;
  EXPECT_EQ(SyntheticWorld(o).numWallTextures(), segments);

  // Normalised 64-column intensity profiles: the best lap-1 match of most
  // lap-2 frames, allowing a shift of a few columns, is within a metre of
  // the true place.
  constexpr int kCols = 64;
  constexpr int kShift = 5;
  std::vector<std::vector<double>> profiles(world.size());
  for (size_t i = 0; i < world.size(); ++i) {
    cv::Mat grey, row;
    cv::cvtColor(world.render(i), grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, row, cv::Size(kCols, 1), 0, 0, cv::INTER_AREA);
    double mean = cv::mean(row)[0];
    for (int c = 0; c < kCols; ++c) profiles[i].push_back(row.at<uint8_t>(0, c) / mean);
  }
  size_t lap1 = firstFrameOfLap(world, 1);
  int good = 0;
  for (size_t q = lap1; q < world.size(); ++q) {
    double best = std::numeric_limits<double>::max();
    size_t best_ref = 0;
    for (size_t r = 0; r < lap1; ++r) {
      for (int shift = -kShift; shift <= kShift; ++shift) {  // heading differences
        double d = 0.0;
        for (int c = kShift; c < kCols - kShift; ++c) {
          d += std::abs(profiles[q][c] - profiles[r][c + shift]);
        }
        if (d < best) {
          best = d;
          best_ref = r;
        }
      }
    }
    good += dist(world.poses()[q], world.poses()[best_ref]) < 1.0;
  }
  EXPECT_GT(good, 0.85 * (world.size() - lap1));
}

void expectConfigError(const SynthOptions& o, const std::string& key) {
  try {
    o.check("synth");
    ADD_FAILURE() << "check() accepted a bad " << key;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("synth"), std::string::npos) << e.what();
  }
}

TEST(SynthOptions, CheckRejectsNonsenseNamingTheKey) {
  EXPECT_NO_THROW(SynthOptions{}.check("synth"));
  SynthOptions o;
  o.width = 0;
  expectConfigError(o, "width");
  o = {};
  o.width = -5;
  expectConfigError(o, "width");
  o = {};
  o.height = 0;
  expectConfigError(o, "height");
  o = {};
  o.laps = 0;
  expectConfigError(o, "laps");
  o = {};
  o.speed = std::numeric_limits<double>::quiet_NaN();
  expectConfigError(o, "speed");
  o = {};
  o.speed = -0.1;
  expectConfigError(o, "speed");
  o = {};
  o.layout = "spiral";
  expectConfigError(o, "layout");
  o = {};
  o.fov_deg = 0.0;
  expectConfigError(o, "fov_deg");
  o = {};
  o.lap_gain = -1.0;
  expectConfigError(o, "lap_gain");
  o = {};
  o.noise_sigma = std::numeric_limits<double>::infinity();
  expectConfigError(o, "noise_sigma");
  o = {};
  o.laps = 9;  // lap 8 would be 4 offsets = 0.8 m off the centreline
  expectConfigError(o, "lateral_offset");
  EXPECT_THROW(SyntheticWorld{o}, Error);
}

TEST(SynthOptions, JsonRoundTripAndUnknownKeys) {
  SynthOptions o = optionsFromJson<SynthOptions>(
      Json{{"width", 64}, {"laps", 3}, {"layout", "loop"}}, "synth.json");
  EXPECT_EQ(o.width, 64);
  EXPECT_EQ(o.laps, 3);
  EXPECT_EQ(o.layout, "loop");
  EXPECT_EQ(o.height, 240);
  Json all = optionsToJson(o);
  EXPECT_EQ(all.size(), 20u);
  EXPECT_EQ(optionsToJson(optionsFromJson<SynthOptions>(all, "resolved")), all);
  try {
    optionsFromJson<SynthOptions>(Json{{"widht", 64}}, "synth.json");
    ADD_FAILURE() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'widht'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("width"), std::string::npos);
  }
  EXPECT_THROW(optionsFromJson<SynthOptions>(Json{{"laps", 0}}, "synth.json"), Error);
}

TEST(SyntheticSequence, RendersTheWorldLazily) {
  SynthOptions o;
  o.width = 80;
  o.height = 60;
  SyntheticWorld world(o);
  auto seq = openSynthetic(o);
  ASSERT_EQ(seq->size(), world.size());
  EXPECT_TRUE(sameBytes(seq->frame(7), world.render(7)));
  EXPECT_EQ(seq->frameName(7), "frame_000007");
  EXPECT_NE(seq->source().find("figure_eight"), std::string::npos);
  try {
    seq->frame(seq->size());
    ADD_FAILURE() << "frame beyond the end accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
  }
}

TEST(SyntheticDataset, WritesPngsAndPoses) {
  SynthOptions o;
  o.width = 32;
  o.height = 24;
  o.laps = 1;
  o.loop_width = 4.0;
  o.loop_height = 4.0;
  o.speed = 0.5;
  SyntheticWorld world(o);
  ASSERT_GT(world.size(), 20u);
  ASSERT_LT(world.size(), 100u);
  std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "ratvision_synth_write";
  std::filesystem::remove_all(dir);
  EXPECT_THROW(writeSyntheticDataset(world, dir), Error);
  std::filesystem::create_directories(dir);
  writeSyntheticDataset(world, dir);
  size_t pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    pngs += entry.path().extension() == ".png";
  }
  EXPECT_EQ(pngs, world.size());
  EXPECT_TRUE(sameBytes(cv::imread((dir / "frame_000003.png").string(), cv::IMREAD_COLOR),
                        world.render(3)));
  std::ifstream csv(dir / "poses.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "frame,x,y,theta");
  size_t rows = 0;
  while (std::getline(csv, line)) {
    size_t frame = 0;
    double x = 0, y = 0, theta = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%zu,%lf,%lf,%lf", &frame, &x, &y, &theta), 4) << line;
    ASSERT_EQ(frame, rows);
    EXPECT_NEAR(x, world.poses()[frame].x, 1e-6);
    EXPECT_NEAR(y, world.poses()[frame].y, 1e-6);
    EXPECT_NEAR(theta, world.poses()[frame].theta, 1e-6);
    ++rows;
  }
  EXPECT_EQ(rows, world.size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ratvision::datasets
