// Dead reckoning in OpenRatSLAM's order and its inverse, the odometry of a
// pose sequence.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "common/error.h"
#include "odometry/odometry.h"

namespace ratvision::odometry {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(WrapAngle, IntoMinusPiExcludedToPiIncluded) {
  EXPECT_EQ(wrapAngle(0.5), 0.5);
  EXPECT_EQ(wrapAngle(kPi), kPi);
  EXPECT_EQ(wrapAngle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(3 * kPi / 2), -kPi / 2);
  EXPECT_DOUBLE_EQ(wrapAngle(-3 * kPi / 2), kPi / 2);
  EXPECT_NEAR(wrapAngle(1000.0), std::remainder(1000.0, 2 * kPi), 1e-12);
  EXPECT_TRUE(std::isnan(wrapAngle(NAN)));
}

TEST(Integrate, TurnsFirstThenMovesAlongTheNewHeading) {
  // dt 0.5: the second step turns a quarter and moves 1 m along the new
  // heading (up); had it moved first, it would end at (1, 0).
  const std::vector<OdometryStep> steps{{9.0, 9.0}, {2.0, kPi}, {4.0, 0.0}};
  const std::vector<Pose2> p = integrate(steps, 0.5, {1.0, 2.0, 0.0});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].x, 1.0);  // steps[0] is not used
  EXPECT_EQ(p[0].y, 2.0);
  EXPECT_EQ(p[0].theta, 0.0);
  EXPECT_NEAR(p[1].x, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(p[1].y, 3.0);
  EXPECT_DOUBLE_EQ(p[1].theta, kPi / 2);
  EXPECT_NEAR(p[2].x, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(p[2].y, 5.0);
  EXPECT_TRUE(integrate({}, 0.1, {}).empty());
}

TEST(Integrate, HeadingIsWrappedAsOpenRatSlamWrapsIt) {
  // Three quarter turns to the left from 0 end at -pi/2, not 3 pi / 2.
  const std::vector<OdometryStep> steps(4, {0.0, kPi / 2});
  const std::vector<Pose2> p = integrate(steps, 1.0, {});
  EXPECT_DOUBLE_EQ(p[2].theta, kPi);
  EXPECT_DOUBLE_EQ(p[3].theta, -kPi / 2);
}

TEST(Integrate, MatchesAPlainLoopInOpenRatSlamsOrder) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<OdometryStep> steps(200);
  for (auto& s : steps) s = {1.5 + u(rng), 2.0 * u(rng)};
  const double dt = 0.1;
  const std::vector<Pose2> p = integrate(steps, dt, {3.0, -1.0, 0.3});
  double x = 3.0, y = -1.0, facing = 0.3;
  for (size_t i = 1; i < steps.size(); ++i) {
    facing += steps[i].vrot * dt;
    while (facing > kPi) facing -= 2 * kPi;
    while (facing <= -kPi) facing += 2 * kPi;
    x += steps[i].vtrans * dt * std::cos(facing);
    y += steps[i].vtrans * dt * std::sin(facing);
    ASSERT_NEAR(p[i].x, x, 1e-12);
    ASSERT_NEAR(p[i].y, y, 1e-12);
    ASSERT_NEAR(p[i].theta, facing, 1e-12);
  }
}

// A unicycle path: each step turns, then moves along the new heading,
// sometimes backwards, with headings wrapping past +-pi.
std::vector<Pose2> unicyclePath(uint64_t seed, size_t n, double dt) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<OdometryStep> steps(n);
  for (auto& s : steps) s = {2.0 * u(rng) + 0.5, 6.0 * u(rng)};
  return integrate(steps, dt, {0.5, 0.25, 3.0});
}

TEST(FromPoses, IsTheInverseOfIntegrateOnAUnicyclePath) {
  const double dt = 0.1;
  const std::vector<Pose2> p = unicyclePath(3, 500, dt);
  const std::vector<OdometryStep> steps = fromPoses(p, dt);
  EXPECT_EQ(steps[0].vtrans, 0.0);
  EXPECT_EQ(steps[0].vrot, 0.0);
  const std::vector<Pose2> q = integrate(steps, dt, p[0]);
  ASSERT_EQ(q.size(), p.size());
  bool backwards = false;
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_NEAR(q[i].x, p[i].x, 1e-9) << i;
    ASSERT_NEAR(q[i].y, p[i].y, 1e-9) << i;
    ASSERT_NEAR(wrapAngle(q[i].theta - p[i].theta), 0.0, 1e-9) << i;
    backwards = backwards || steps[i].vtrans < 0;
  }
  EXPECT_TRUE(backwards);
  // And the other way: the steps come back.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<OdometryStep> s(100);
  for (size_t i = 1; i < s.size(); ++i) s[i] = {u(rng), 3.0 * u(rng)};
  const std::vector<OdometryStep> back = fromPoses(integrate(s, dt, {}), dt);
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(back[i].vtrans, s[i].vtrans, 1e-9);
    EXPECT_NEAR(back[i].vrot, s[i].vrot, 1e-9);
  }
}

TEST(FromPoses, TurnRateWrapsAndSidewaysMotionIsLost) {
  // Heading 3 to -3 is a turn of 2 pi - 6 = +0.283 rad, not -6.
  std::vector<OdometryStep> s = fromPoses({{0, 0, 3.0}, {0, 0, -3.0}}, 0.5);
  EXPECT_NEAR(s[1].vrot, (2 * kPi - 6.0) / 0.5, 1e-12);
  // Facing +x and moving 1 m along +y: no forward motion at all.
  s = fromPoses({{0, 0, 0}, {0, 1, 0}}, 1.0);
  EXPECT_NEAR(s[1].vtrans, 0.0, 1e-15);
  // Heading 60 degrees off the direction of travel: half the distance.
  s = fromPoses({{0, 0, kPi / 3}, {2, 0, kPi / 3}}, 1.0);
  EXPECT_NEAR(s[1].vtrans, 1.0, 1e-12);
  // Moving along the old heading, then turning: the projection on the new
  // heading, so integrating it does not give the pose back.
  s = fromPoses({{0, 0, 0}, {1, 0, kPi / 2}}, 1.0);
  EXPECT_NEAR(s[1].vtrans, 0.0, 1e-15);
}

TEST(FromPoses, BadInputIsAnInputError) {
  EXPECT_THROW(fromPoses({{0, 0, 0}}, 0.0), Error);
  EXPECT_THROW(fromPoses({{0, 0, 0}}, -1.0), Error);
  EXPECT_THROW(fromPoses({{0, 0, 0}, {NAN, 0, 0}}, 0.1), Error);
  EXPECT_THROW(fromPoses({{0, 0, INFINITY}}, 0.1), Error);
  EXPECT_TRUE(fromPoses({}, 0.1).empty());
}

}  // namespace
}  // namespace ratvision::odometry
