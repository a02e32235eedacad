// Similarity alignment (Umeyama 1991) and the absolute trajectory error:
// hand-computed cases, Eigen's own umeyama() as a reference, and the
// degenerate inputs.
#include "eval/trajectory.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"

namespace ratvision::eval {
namespace {

std::vector<Pose2> randomPath(uint64_t seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Pose2> p(n);
  for (auto& q : p) q = {u(rng), u(rng), 0.1 * u(rng)};
  return p;
}

TEST(AlignUmeyama, RotatedScaledTranslatedPathAlignsToZeroError) {
  const std::vector<Pose2> est = randomPath(1, 50);
  const Similarity2 truth_of_est{2.5, 2.0, -3.0, 7.0};  // 2.0 rad: beyond a quarter turn
  std::vector<Pose2> truth;
  truth.reserve(est.size());
  for (const Pose2& p : est) truth.push_back(truth_of_est.apply(p));
  const TrajectoryError e = absoluteTrajectoryError(est, truth);
  EXPECT_NEAR(e.alignment.scale, 2.5, 1e-12);
  EXPECT_NEAR(e.alignment.rotation, 2.0, 1e-12);
  EXPECT_NEAR(e.alignment.tx, -3.0, 1e-11);
  EXPECT_NEAR(e.alignment.ty, 7.0, 1e-11);
  EXPECT_LT(e.rmse, 1e-11);
  EXPECT_LT(e.max, 1e-11);
  ASSERT_EQ(e.errors.size(), 50u);
  // Rigid: a constant offset is removed, the scale stays 1.
  std::vector<Pose2> shifted = est;
  for (Pose2& p : shifted) p.x += 0.3, p.y -= 0.4;
  const TrajectoryError r = absoluteTrajectoryError(est, shifted, false);
  EXPECT_EQ(r.alignment.scale, 1.0);
  EXPECT_NEAR(r.alignment.tx, 0.3, 1e-12);
  EXPECT_NEAR(r.alignment.ty, -0.4, 1e-12);
  EXPECT_LT(r.rmse, 1e-12);
}

TEST(AbsoluteTrajectoryError, HandComputedResidual) {
  // Truth: the four points (+-1, 0), (0, +-1); the estimate pushes the x
  // pair out by d = 0.5 and the y pair in by d. By symmetry the alignment
  // has no rotation or translation; Sigma = diag(1 + d, 1 - d) / 2, the
  // variance of the estimate is 1 + d^2, so the scale is 1 / (1 + d^2) =
  // 0.8: the x pair lands at 1.2 (error 0.2), the y pair at 0.4 (error
  // 0.6). RMSE sqrt((2 * 0.04 + 2 * 0.36) / 4) = sqrt(0.2). Without the
  // scale every error is 0.5.
  const std::vector<Pose2> truth{{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  const std::vector<Pose2> est{{1.5, 0, 0}, {0, 0.5, 0}, {-1.5, 0, 0}, {0, -0.5, 0}};
  const TrajectoryError e = absoluteTrajectoryError(est, truth);
  EXPECT_NEAR(e.alignment.scale, 0.8, 1e-12);
  EXPECT_NEAR(e.alignment.rotation, 0.0, 1e-12);
  EXPECT_NEAR(e.rmse, std::sqrt(0.2), 1e-12);
  EXPECT_NEAR(e.max, 0.6, 1e-12);
  EXPECT_NEAR(e.errors[0], 0.2, 1e-12);
  EXPECT_NEAR(e.errors[1], 0.6, 1e-12);
  const TrajectoryError rigid = absoluteTrajectoryError(est, truth, false);
  EXPECT_NEAR(rigid.rmse, 0.5, 1e-12);
  EXPECT_NEAR(rigid.max, 0.5, 1e-12);
}

TEST(AlignUmeyama, AgreesWithEigensUmeyamaAndNeverReflects) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (bool mirror : {false, true}) {
    SCOPED_TRACE(mirror ? "mirrored" : "plain");
    const std::vector<Pose2> est = randomPath(2, 30);
    std::vector<Pose2> truth;
    const Similarity2 s{0.7, -1.0, 1.0, 2.0};
    for (const Pose2& p : est) {
      Pose2 q = s.apply(p);
      if (mirror) q.x = -q.x;  // no rotation can undo this
      truth.push_back({q.x + noise(rng), q.y + noise(rng), 0});
    }
    Eigen::MatrixXd src(2, est.size()),
        dst(2, est.size());  // dynamic: GCC 12 warns falsely on 2 x N
    for (size_t i = 0; i < est.size(); ++i) {
      src.col(static_cast<Eigen::Index>(i)) << est[i].x, est[i].y;
      dst.col(static_cast<Eigen::Index>(i)) << truth[i].x, truth[i].y;
    }
    for (bool scale : {true, false}) {
      const Eigen::Matrix3d m = Eigen::umeyama(src, dst, scale);
      const Similarity2 a = alignUmeyama(est, truth, scale);
      const double c = std::hypot(m(0, 0), m(1, 0));
      EXPECT_GT(m.block(0, 0, 2, 2).determinant(), 0);
      EXPECT_NEAR(a.scale, c, 1e-10);
      EXPECT_NEAR(a.rotation, std::atan2(m(1, 0), m(0, 0)), 1e-10);
      EXPECT_NEAR(a.tx, m(0, 2), 1e-10);
      EXPECT_NEAR(a.ty, m(1, 2), 1e-10);
    }
    const TrajectoryError e = absoluteTrajectoryError(est, truth);
    if (mirror)
      EXPECT_GT(e.rmse, 1.0);
    else
      EXPECT_LT(e.rmse, 0.6);  // the noise, about 0.3 * sqrt(2)
  }
}

TEST(AlignUmeyama, DegenerateInputs) {
  auto input = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(input([] { alignUmeyama({}, {}); }).find("at least 2 poses, got 0"), std::string::npos);
  EXPECT_NE(input([] {
              alignUmeyama({{0, 0, 0}}, {{1, 1, 0}});
            }).find("at least 2 poses, got 1"),
            std::string::npos);
  EXPECT_NE(input([] {
              alignUmeyama({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}});
            }).find("2 poses, the ground truth 1"),
            std::string::npos);
  EXPECT_NE(input([] {
              alignUmeyama({{0, 0, 0}, {NAN, 0, 0}}, {{0, 0, 0}, {1, 0, 0}});
            }).find("position 1"),
            std::string::npos);
  EXPECT_NE(input([] {
              alignUmeyama({{0, 0, 0}, {1, 0, 0}}, {{0, INFINITY, 0}, {1, 0, 0}});
            }).find("position 0"),
            std::string::npos);
  // An estimate that does not move: moved onto the true centroid, and the
  // error is the spread of the truth about it.
  const std::vector<Pose2> still(3, Pose2{5, 5, 0});
  const std::vector<Pose2> truth{{0, 0, 0}, {3, 0, 0}, {0, 3, 0}};
  const TrajectoryError e = absoluteTrajectoryError(still, truth);
  EXPECT_EQ(e.alignment.scale, 1.0);
  EXPECT_EQ(e.alignment.rotation, 0.0);
  EXPECT_DOUBLE_EQ(e.alignment.tx, -4.0);
  EXPECT_DOUBLE_EQ(e.alignment.ty, -4.0);
  EXPECT_NEAR(e.rmse, std::sqrt((2.0 + 5.0 + 5.0) / 3), 1e-12);  // about the centroid (1, 1)
  // A truth that does not move: scale 0, every point maps onto it.
  const TrajectoryError z = absoluteTrajectoryError(truth, still);
  EXPECT_EQ(z.alignment.scale, 0.0);
  EXPECT_NEAR(z.rmse, 0.0, 1e-12);
  const Similarity2 r = alignUmeyama(truth, still, false);
  EXPECT_EQ(r.scale, 1.0);
  EXPECT_EQ(r.rotation, 0.0);
  EXPECT_DOUBLE_EQ(r.tx, 4.0);
}

TEST(Similarity2, TurnsTheHeadingToo) {
  const Pose2 p = Similarity2{2.0, std::numbers::pi / 2, 1.0, 0.0}.apply({1.0, 0.0, 0.25});
  EXPECT_NEAR(p.x, 1.0, 1e-15);
  EXPECT_NEAR(p.y, 2.0, 1e-15);
  EXPECT_NEAR(p.theta, 0.25 + std::numbers::pi / 2, 1e-15);
}

}  // namespace
}  // namespace ratvision::eval
