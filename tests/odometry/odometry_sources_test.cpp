// Odometry from CSV files, from the synthetic world's poses, and with
// seeded Gaussian noise.
#include "odometry/odometry_sources.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "tests/datasets/input_error.h"
#include "tests/support/temp_dir.h"

namespace ratvision::odometry {
namespace {

using ratvision::testing::has;
using ratvision::testing::inputError;
using ratvision::testing::writeFile;

TEST(OdometryCsv, ReadsVelocitiesWithOrWithoutHeader) {
  for (const std::string header : {"", "frame,vtrans,vrot\n"}) {
    const auto path = writeFile("v.csv", header + "0,5,5\n1,1.5,-0.25\n2,0,0.5\n");
    const std::vector<OdometryStep> s = loadOdometryCsv(path, 3, 10.0);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0].vtrans, 0.0);  // frame 0 has no motion, whatever its row says
    EXPECT_EQ(s[0].vrot, 0.0);
    EXPECT_EQ(s[1].vtrans, 1.5);
    EXPECT_EQ(s[1].vrot, -0.25);
    EXPECT_EQ(s[2].vtrans, 0.0);
    EXPECT_EQ(s[2].vrot, 0.5);
  }
}

TEST(OdometryCsv, PosesAreDifferentiatedAtTheCameraRate) {
  const auto path = writeFile(
      "p.csv",
      "frame,x,y,theta\n0,1,1,0\n1,1,1.5,1.5707963267948966\n2,1,2.5,1.5707963267948966\n");
  const std::vector<OdometryStep> s = loadOdometryCsv(path, 3, 4.0);  // dt 0.25
  const std::vector<OdometryStep> ref =
      fromPoses({{1, 1, 0}, {1, 1.5, std::numbers::pi / 2}, {1, 2.5, std::numbers::pi / 2}}, 0.25);
  ASSERT_EQ(s.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(s[i].vtrans, ref[i].vtrans);
    EXPECT_EQ(s[i].vrot, ref[i].vrot);
  }
  EXPECT_NEAR(s[1].vtrans, 2.0, 1e-12);  // 0.5 m in 0.25 s
  EXPECT_NEAR(s[1].vrot, 2 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(s[2].vtrans, 4.0, 1e-12);
}

TEST(OdometryCsv, FramesMustBeZeroToNMinusOneInOrderOnePerRow) {
  auto error = [](const std::string& text, size_t frames = 3) {
    const auto path = writeFile("bad.csv", text);
    return inputError([&] { loadOdometryCsv(path, frames, 10.0); });
  };
  const std::string f = (ratvision::testing::tmpRoot() / "bad.csv").string();
  EXPECT_TRUE(has(error("0,0,0\n1,0,0\n3,0,0\n", 4),
                  f + ":3: frame 3 where frame 2 was expected"));  // missing
  EXPECT_TRUE(has(error("frame,vtrans,vrot\n0,0,0\n1,0,0\n1,0,0\n"),
                  f + ":4: frame 1 is given twice (lines 3 and 4)"));
  EXPECT_TRUE(has(error("0,0,0\n2,0,0\n1,0,0\n"),
                  f + ":2: frame 2 where frame 1 was expected"));  // out of order
  EXPECT_TRUE(has(error("1,0,0\n2,0,0\n"), f + ":1: frame 1 where frame 0 was expected"));
  EXPECT_TRUE(has(error("0,0,0\n1,0,0\n"),
                  f + ": ends at line 2 after frame 1; the sequence has 3 frames"));
  EXPECT_TRUE(has(error("0,0,0\n1,0,0\n2,0,0\n3,0,0\n"),
                  f + ":4: frame index 3 is beyond the sequence (3 frames)"));
  EXPECT_TRUE(has(error(""), f + ": no odometry rows"));
  EXPECT_TRUE(has(error("frame,vtrans,vrot\n"), f + ": no odometry rows"));
}

TEST(OdometryCsv, ValuesMustBeFiniteNumbersAndRowsAlike) {
  auto error = [](const std::string& text) {
    const auto path = writeFile("bad.csv", text);
    return inputError([&] { loadOdometryCsv(path, 3, 10.0); });
  };
  const std::string f = (ratvision::testing::tmpRoot() / "bad.csv").string();
  EXPECT_TRUE(has(error("0,0,0\n1,nan,0\n2,0,0\n"), f + ":2: column 2 'nan' is not a number"));
  EXPECT_TRUE(has(error("0,0,0\n1,0,inf\n2,0,0\n"), f + ":2: column 3 'inf' is not a number"));
  EXPECT_TRUE(
      has(error("0,0,0,0\n1,0,0,-inf\n2,0,0,0\n"), f + ":2: column 4 '-inf' is not a number"));
  EXPECT_TRUE(has(error("0,0,0\n1,x,0\n2,0,0\n"), f + ":2: column 2 'x' is not a number"));
  // Finite poses whose motion over dt 0.1 overflows (-2e308 m/s, then -inf rad/s) from frame 1.
  EXPECT_TRUE(has(error("0,0,0,0\n1,1e307,0,0\n2,-1e307,0,0\n"),
                  f + ":3: the motion from frame 1 is not finite"));
  EXPECT_TRUE(has(error("0,0,0,0\n1,0,0,1.7e308\n2,0,0,-1.7e308\n"),
                  f + ":3: the motion from frame 1 is not finite"));
  EXPECT_TRUE(has(error("0,1e999,0\n1,0,0\n2,0,0\n"), f + ":1: column 2 '1e999' is not a number"));
  EXPECT_TRUE(has(error("0,0,0\n1,0,0,0\n2,0,0\n"),
                  f + ":2: expected 3 columns (frame,vtrans,vrot, as line 1), got 4"));
  EXPECT_TRUE(has(error("0,0,0,0\n1,0,0\n2,0,0,0\n"),
                  f + ":2: expected 4 columns (frame,x,y,theta, as line 1), got 3"));
  EXPECT_TRUE(has(error("0,0\n1,0\n2,0\n"),
                  f + ":1: expected 3 columns (frame,vtrans,vrot) or 4 (frame,x,y,theta), got 2"));
  EXPECT_TRUE(has(error("0,0,0\n1.5,0,0\n2,0,0\n"),
                  f + ":2: frame index '1.5' must be a non-negative integer"));
  EXPECT_TRUE(
      has(inputError([] { loadOdometryCsv(ratvision::testing::tmpRoot() / "none.csv", 3, 10.0); }),
          "none.csv: no such file"));
}

TEST(SyntheticOdometry, IsTheWorldsPosesDifferentiated) {
  datasets::SynthOptions o;
  o.laps = 1;
  const datasets::SyntheticWorld world(o);
  const std::vector<OdometryStep> s = syntheticOdometry(world, 10.0);
  const std::vector<OdometryStep> ref = fromPoses(world.poses(), 0.1);
  ASSERT_EQ(s.size(), world.size());
  for (size_t i = 0; i < s.size(); ++i) {
    ASSERT_EQ(s[i].vtrans, ref[i].vtrans);
    ASSERT_EQ(s[i].vrot, ref[i].vrot);
  }
  // The camera moves `speed` metres a frame along its path. The projection
  // on the new heading is a little less: the heading wobbles about the
  // direction of travel, and in a corner the chord of a frame's arc points
  // half a frame's turn behind the new heading (cos 0.1 rad = 0.995).
  for (size_t i = 1; i < s.size(); ++i) {
    ASSERT_LE(s[i].vtrans, 1.2 + 1e-9) << i;
    ASSERT_GT(s[i].vtrans, 1.2 * 0.99) << i;
  }
  EXPECT_THROW(syntheticOdometry(world, 0.0), Error);
}

// Box-Muller as the header states it, over a plain std::mt19937_64.
std::vector<double> referenceNormals(uint64_t seed, size_t n) {
  std::mt19937_64 g(seed);
  std::vector<double> out;
  while (out.size() < n) {
    const double u1 = 1.0 - static_cast<double>(g() >> 11) / 9007199254740992.0;
    const double u2 = static_cast<double>(g() >> 11) / 9007199254740992.0;
    const double r = std::sqrt(-2.0 * std::log(u1));
    out.push_back(r * std::cos(2.0 * std::numbers::pi * u2));
    out.push_back(r * std::sin(2.0 * std::numbers::pi * u2));
  }
  return out;
}

TEST(OdometryNoise, IsBoxMullerOverMt19937InFrameOrder) {
  std::vector<OdometryStep> steps(2001, {1.0, 0.5});
  steps[0] = {0.3, 0.1};
  OdometryNoiseOptions noise;
  noise.vtrans_sigma = 0.2;
  noise.vrot_sigma = 0.05;
  noise.seed = 42;
  const std::vector<OdometryStep> a = addNoise(steps, noise);
  const std::vector<double> z = referenceNormals(42, 4000);
  EXPECT_EQ(a[0].vtrans, 0.3);  // frame 0 is kept
  EXPECT_EQ(a[0].vrot, 0.1);
  double mean_t = 0, var_t = 0, mean_r = 0, var_r = 0;
  for (size_t i = 1; i < a.size(); ++i) {
    ASSERT_EQ(a[i].vtrans, 1.0 + 0.2 * z[2 * (i - 1)]) << i;
    ASSERT_EQ(a[i].vrot, 0.5 + 0.05 * z[2 * (i - 1) + 1]) << i;
    mean_t += a[i].vtrans - 1.0;
    var_t += (a[i].vtrans - 1.0) * (a[i].vtrans - 1.0);
    mean_r += a[i].vrot - 0.5;
    var_r += (a[i].vrot - 0.5) * (a[i].vrot - 0.5);
  }
  const double n = 2000;
  EXPECT_NEAR(mean_t / n, 0.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var_t / n), 0.2, 0.2 * 0.08);
  EXPECT_NEAR(mean_r / n, 0.0, 4 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var_r / n), 0.05, 0.05 * 0.08);
  // The same seed gives the same noise, another seed other noise; sigma 0 none.
  EXPECT_EQ(addNoise(steps, noise)[7].vtrans, a[7].vtrans);
  noise.seed = 43;
  EXPECT_NE(addNoise(steps, noise)[7].vtrans, a[7].vtrans);
  noise.vtrans_sigma = noise.vrot_sigma = 0.0;
  const std::vector<OdometryStep> none = addNoise(steps, noise);
  for (size_t i = 0; i < steps.size(); ++i) {
    ASSERT_EQ(none[i].vtrans, steps[i].vtrans) << i;
    ASSERT_EQ(none[i].vrot, steps[i].vrot) << i;
  }
  EXPECT_TRUE(addNoise({}, noise).empty());
}

TEST(OdometryNoise, NegativeSigmaIsAConfigError) {
  OdometryNoiseOptions noise;
  noise.vrot_sigma = -0.1;
  try {
    addNoise({}, noise);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("'vrot_sigma'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(optionsFromJson<OdometryNoiseOptions>(Json{{"sigma", 1}}, "noise"), Error);
}

}  // namespace
}  // namespace ratvision::odometry
