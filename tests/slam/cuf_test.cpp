// The Causal Update filter: fusions and consents computed by hand and
// against the information form, wrap-around, the prediction's Jacobians,
// Algorithm IV.1's bookkeeping, the paper's 1-D example (section V-A) and
// long runs that must stay finite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "common/error.h"
#include "slam/angles.h"
#include "slam/cuf.h"

namespace ratvision::slam {
namespace {

constexpr double kPi = std::numbers::pi;
using Filter = CausalUpdateFilter;

CufGaussian gaussian(double x, double y, double theta, Eigen::Vector3d sigma, double weight = 1.0) {
  CufGaussian g;
  g.mean = {x, y, theta};
  g.cov = sigma.cwiseProduct(sigma).asDiagonal();
  g.weight = weight;
  return g;
}
CufGaussian at(double x, double sigma = 1.0, double weight = 1.0) {
  return gaussian(x, 0, 0, {sigma, sigma, sigma}, weight);
}

// Options with no process noise, so that hand computations stay short.
CufOptions noiseless() {
  CufOptions o;
  o.sigma_trans_per_m = o.sigma_rot_per_rad = o.sigma_rot_per_m = 0.0;
  o.sigma_xy_per_s = o.sigma_theta_per_s = 0.0;
  return o;
}

Eigen::Matrix3d randomSpd(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d a;
  for (int i = 0; i < 9; ++i) a(i / 3, i % 3) = u(rng);
  return a * a.transpose() + 0.1 * Eigen::Matrix3d::Identity();
}

// ---------------------------------------------------------------- fusion

TEST(CufFusion, HandComputedOneDimensionalFusion) {
  // x: N(0, 1) and N(2, 3): mean 0 + 1/4 * 2, variance 1 * 3 / 4. y and theta: N(0,1) twice.
  const CufGaussian a = gaussian(0, 0, 0, {1, 1, 1}, 0.25);
  const CufGaussian b = gaussian(2, 0, 0, {std::sqrt(3.0), 1, 1}, 0.5);
  const CufGaussian f = Filter::fuse(a, b);
  EXPECT_NEAR(f.mean.x(), 0.5, 1e-12);
  EXPECT_NEAR(f.mean.y(), 0.0, 1e-12);
  EXPECT_NEAR(f.cov(0, 0), 0.75, 1e-12);
  EXPECT_NEAR(f.cov(1, 1), 0.5, 1e-12);
  EXPECT_NEAR(f.cov(2, 2), 0.5, 1e-12);
  EXPECT_NEAR(f.cov(0, 1), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(f.weight, 0.75);  // the sum of the parents' weights
  EXPECT_NEAR(Filter::consent(a, b), 1.0, 1e-12);  // 2 / sqrt(1 + 3)
}

TEST(CufFusion, HandComputedConsentOfTwoCorrelatedGaussians) {
  // S1 + S2 = [[2, 1], [1, 2]] in x-y, difference (1, 1): d^2 = (2 - 1 - 1 + 2) / 3.
  CufGaussian a = at(0.0), b = at(0.0);
  a.cov << 1.5, 0.5, 0, 0.5, 1.0, 0, 0, 0, 1;
  b.cov << 0.5, 0.5, 0, 0.5, 1.0, 0, 0, 0, 1;
  b.mean = {1, 1, 0};
  EXPECT_NEAR(Filter::consent(a, b), std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(Filter::consent(b, a), std::sqrt(2.0 / 3.0), 1e-12);
  // Theta alone: difference 0.3 over variances 0.04 + 0.05.
  EXPECT_NEAR(Filter::consent(gaussian(0, 0, 0.1, {1, 1, 0.2}), gaussian(0, 0, 0.4, {1, 1, std::sqrt(0.05)})),
              0.3 / std::sqrt(0.09), 1e-12);
}

TEST(CufFusion, EqualsTheInformationFormAndIsSymmetric) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    CufGaussian a, b;
    a.cov = randomSpd(rng);
    b.cov = randomSpd(rng);
    a.mean = {u(rng), u(rng), u(rng)};
    b.mean = {u(rng), u(rng), u(rng)};  // |theta difference| < 2: no wrap
    const Eigen::Matrix3d ia = a.cov.inverse(), ib = b.cov.inverse();
    const Eigen::Matrix3d s = (ia + ib).inverse();
    const Eigen::Vector3d m = s * (ia * a.mean + ib * b.mean);
    const Eigen::Vector3d d = a.mean - b.mean;
    const double consent = std::sqrt(d.dot((a.cov + b.cov).inverse() * d));
    for (const CufGaussian& f : {Filter::fuse(a, b), Filter::fuse(b, a)}) {
      EXPECT_LT((f.mean - m).cwiseAbs().maxCoeff(), 1e-9) << trial;
      EXPECT_LT((f.cov - s).cwiseAbs().maxCoeff(), 1e-9) << trial;
      EXPECT_EQ(f.cov, f.cov.transpose());
    }
    EXPECT_NEAR(Filter::consent(a, b), consent, 1e-9);
  }
}

// ---------------------------------------------------------------- angles

TEST(CufWrap, WrapAngleLandsInTheHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(3 * kPi), kPi);
  EXPECT_NEAR(wrapAngle(2 * kPi + 0.5), 0.5, 1e-12);
  EXPECT_NEAR(wrapAngle(-2 * kPi - 0.5), -0.5, 1e-12);
  EXPECT_NEAR(wrapAngle(kPi + 0.1), -kPi + 0.1, 1e-12);
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12);
  }
}

TEST(CufWrap, ConsentAcrossThePiCutUsesTheShortWay) {
  const Eigen::Vector3d s{1, 1, 0.1};
  const double across = Filter::consent(gaussian(0, 0, kPi - 0.1, s), gaussian(0, 0, -kPi + 0.1, s));
  const double plain = Filter::consent(gaussian(0, 0, 0.1, s), gaussian(0, 0, -0.1, s));
  EXPECT_NEAR(across, plain, 1e-12);
  EXPECT_NEAR(across, 0.2 / std::sqrt(0.02), 1e-12);
}

TEST(CufWrap, FusionAcrossThePiCutIsTheSameEitherWayRound) {
  // Equal variances: the midpoint of 3.0 and -3.0 the short way is pi.
  const Eigen::Vector3d s{1, 1, 0.5};
  EXPECT_NEAR(Filter::fuse(gaussian(0, 0, 3.0, s), gaussian(0, 0, -3.0, s)).mean.z(), kPi, 1e-12);
  // Variances 1 and 3 at 3.1 and -3.1: 3.1 + (2 pi - 6.2) / 4, from either side.
  const CufGaussian a = gaussian(0, 0, 3.1, {1, 1, 1});
  const CufGaussian b = gaussian(0, 0, -3.1, {1, 1, std::sqrt(3.0)});
  const double expected = 3.1 + (2 * kPi - 6.2) / 4;
  EXPECT_NEAR(Filter::fuse(a, b).mean.z(), expected, 1e-12);
  EXPECT_NEAR(Filter::fuse(b, a).mean.z(), expected, 1e-12);
  // A fused mean past pi comes back wrapped.
  const CufGaussian c = gaussian(0, 0, 3.1, {1, 1, 1});
  const CufGaussian d = gaussian(0, 0, -2.9, {1, 1, 1});
  EXPECT_NEAR(Filter::fuse(c, d).mean.z(), -kPi + 0.1, 1e-12);
}

TEST(CufWrap, PredictionFromEquivalentHeadingsIsIdenticalAndWraps) {
  Filter f(noiseless()), g(noiseless());
  f.setMixture({gaussian(1, 2, 3.0, {1, 1, 0.1})});
  g.setMixture({gaussian(1, 2, 3.0 - 2 * kPi, {1, 1, 0.1})});
  for (Filter* h : {&f, &g}) h->predict({2.0, 1.0}, 0.5);  // turn 0.5 past pi
  const double theta = 3.5 - 2 * kPi;
  EXPECT_NEAR(f.pose().theta, theta, 1e-12);
  EXPECT_NEAR(g.pose().theta, theta, 1e-12);
  EXPECT_NEAR(f.pose().x, 1 + std::cos(theta), 1e-12);
  EXPECT_NEAR(f.pose().y, 2 + std::sin(theta), 1e-12);
  EXPECT_LT((f.mixture()[0].cov - g.mixture()[0].cov).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CufWrap, DistanceIsScaledEuclideanWithTheAngleWrapped) {
  CufOptions o;
  o.distance_unit_xy = 2.0;
  o.distance_unit_theta = 0.1;
  const Filter f(o);
  EXPECT_NEAR(f.distance({0, 0, 0}, {6, 8, 0}), 5.0, 1e-12);
  EXPECT_NEAR(f.distance({0, 0, kPi - 0.15}, {0, 0, -kPi + 0.15}), 3.0, 1e-12);
  EXPECT_NEAR(f.distance({1, 1, 0.2}, {7, 9, -0.2}), std::sqrt(25.0 + 16.0), 1e-12);
  // Defaults: one OpenRatSLAM pose cell, 1 m or 10 degrees.
  const Filter d{CufOptions{}};
  EXPECT_NEAR(d.distance({0, 0, 0}, {0, 0, 10 * kPi / 180}), 1.0, 1e-12);
  EXPECT_NEAR(d.distance({0, 0, 0}, {0, 1, 0}), 1.0, 1e-12);
}

// ---------------------------------------------------------------- prediction

TEST(CufPredict, ZeroMotionChangesNothingButTheCovariance) {
  CufOptions o;
  o.sigma_xy_per_s = 0.2;
  o.sigma_theta_per_s = 0.03;
  Filter f(o);
  CufMixture m = {gaussian(1, 2, 0.5, {1, 2, 0.3}, 0.6), gaussian(-4, 0, -2.0, {0.5, 0.5, 0.1}, 0.4)};
  m[0].cov(0, 1) = m[0].cov(1, 0) = 0.4;
  f.setMixture(m);
  f.predict({0.0, 0.0}, 2.0);
  ASSERT_EQ(f.hypotheses(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(f.mixture()[i].mean, m[i].mean);
    EXPECT_EQ(f.mixture()[i].weight, m[i].weight);
    const Eigen::Matrix3d grown = f.mixture()[i].cov - m[i].cov;
    EXPECT_NEAR(grown(0, 0), 0.04 * 2.0, 1e-12);
    EXPECT_NEAR(grown(1, 1), 0.04 * 2.0, 1e-12);
    EXPECT_NEAR(grown(2, 2), 0.0009 * 2.0, 1e-12);
    EXPECT_NEAR(grown(0, 1), 0.0, 1e-12);
    EXPECT_NEAR(grown(1, 2), 0.0, 1e-12);
  }
}

TEST(CufPredict, TurnsFirstThenMovesAlongTheNewHeading) {
  Filter f(noiseless());
  f.predict({1.0, kPi / 2}, 1.0);
  EXPECT_NEAR(f.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(f.pose().y, 1.0, 1e-12);
  EXPECT_NEAR(f.pose().theta, kPi / 2, 1e-12);
}

TEST(CufPredict, HandComputedNoiseOfAStraightMove) {
  // theta 0, 2 m: F = [[1,0,0],[0,1,2],[0,0,1]]; motion noise (0.1^2 * 2, 0.05^2 * 2)
  // through U = [[1,0],[0,2],[0,1]]; diffusion 0.01^2 * 0.5 and 0.02^2 * 0.5.
  CufOptions o;
  o.sigma_trans_per_m = 0.1;
  o.sigma_rot_per_rad = 0.3;  // no turn: no effect
  o.sigma_rot_per_m = 0.05;
  o.sigma_xy_per_s = 0.01;
  o.sigma_theta_per_s = 0.02;
  Filter f(o);
  f.setMixture({gaussian(0, 0, 0, {1, 1, 0.5})});
  f.predict({4.0, 0.0}, 0.5);
  const Eigen::Matrix3d& c = f.mixture()[0].cov;
  const double mt = 0.01 * 2, mr = 0.0025 * 2, dxy = 0.0001 * 0.5, dth = 0.0004 * 0.5;
  EXPECT_NEAR(f.pose().x, 2.0, 1e-12);
  EXPECT_NEAR(c(0, 0), 1 + mt + dxy, 1e-12);
  EXPECT_NEAR(c(1, 1), 1 + 4 * 0.25 + 4 * mr + dxy, 1e-12);
  EXPECT_NEAR(c(2, 2), 0.25 + mr + dth, 1e-12);
  EXPECT_NEAR(c(1, 2), 2 * 0.25 + 2 * mr, 1e-12);
  EXPECT_NEAR(c(2, 1), c(1, 2), 0.0);
  EXPECT_NEAR(c(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(c(0, 2), 0.0, 1e-12);
}

TEST(CufPredict, CovarianceFollowsTheNumericalJacobianOfTheMotion) {
  // Without noise, cov' = J cov J^T with J the central-difference Jacobian of the mean's motion.
  const odometry::OdometryStep odo{3.0, -0.7};
  const double dt = 0.4;
  auto move = [&](const Eigen::Vector3d& s) {
    Filter f(noiseless());
    f.setMixture({gaussian(s.x(), s.y(), s.z(), {1, 1, 1})});
    f.predict(odo, dt);
    return Eigen::Vector3d(f.pose().x, f.pose().y, f.pose().theta);
  };
  const Eigen::Vector3d s0{1.0, -2.0, 2.2};
  Eigen::Matrix3d jac;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h(k) = 1e-6;
    jac.col(k) = (move(s0 + h) - move(s0 - h)) / 2e-6;
  }
  std::mt19937 rng(3);
  CufGaussian g;
  g.mean = s0;
  g.cov = randomSpd(rng);
  Filter f(noiseless());
  f.setMixture({g});
  f.predict(odo, dt);
  EXPECT_LT((f.mixture()[0].cov - jac * g.cov * jac.transpose()).cwiseAbs().maxCoeff(), 1e-6);
}

// ---------------------------------------------------------------- update

TEST(CufUpdate, FigureThreeTwoPriorsTwoEvidencesGiveThreePosteriors) {
  Filter f(CufOptions{});
  f.setMixture({at(0, 1, 0.5), at(10, 1, 0.5)});
  f.update({at(10.5, 1, 0.1), at(20, 1, 0.1)});
  // fused (10, 10.5) weight 0.6; prior 0 weight 0.5; evidence 20 weight 0.1; sum 1.2.
  ASSERT_EQ(f.hypotheses(), 3u);
  const CufMixture& m = f.mixture();
  EXPECT_NEAR(m[0].mean.x(), 10.25, 1e-12);
  EXPECT_NEAR(m[0].cov(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(m[0].weight, 0.6 / 1.2, 1e-12);
  EXPECT_EQ(m[1].mean.x(), 0.0);
  EXPECT_EQ(m[1].cov(0, 0), 1.0);
  EXPECT_NEAR(m[1].weight, 0.5 / 1.2, 1e-12);
  EXPECT_EQ(m[2].mean.x(), 20.0);
  EXPECT_NEAR(m[2].weight, 0.1 / 1.2, 1e-12);
  EXPECT_NEAR(f.pose().x, 10.25, 1e-12);
}

TEST(CufUpdate, ConsentIsStrictlyBelowTheThreshold) {
  // Variances 0.5 + 0.5 = 1 exactly: d is the distance, 3 exactly at 3 m.
  const double s = std::sqrt(0.5);
  Filter f(CufOptions{});
  f.setMixture({at(0.0, s)});
  f.update({at(3.0, s, 0.1)});  // d = 3: kept apart
  EXPECT_EQ(f.hypotheses(), 2u);
  f.setMixture({at(0.0, s)});
  f.update({at(2.999, s, 0.1)});  // fused
  EXPECT_EQ(f.hypotheses(), 1u);
  // The same rule when posteriors meet in INCORPORATE.
  f.setMixture({at(0.0, s), at(3.0, s)});
  f.update({});
  EXPECT_EQ(f.hypotheses(), 2u);
  f.setMixture({at(0.0, s), at(2.999, s)});
  f.update({});
  EXPECT_EQ(f.hypotheses(), 1u);
}

TEST(CufUpdate, APriorInConsentWithTwoEvidencesCountsInBoth) {
  // Prior N(0, 10^2) and evidences at -5 and 5 (sigma 1): both consent with the prior,
  // the two products (means -+5 * 100/101, sigma ~1) do not consent with each other.
  Filter f(CufOptions{});
  f.setMixture({at(0, 10, 1.0)});
  f.update({at(-5, 1, 0.1), at(5, 1, 0.1)});
  ASSERT_EQ(f.hypotheses(), 2u);
  EXPECT_NEAR(f.mixture()[0].mean.x(), -500.0 / 101, 1e-12);
  EXPECT_NEAR(f.mixture()[1].mean.x(), 500.0 / 101, 1e-12);
  EXPECT_NEAR(f.mixture()[0].cov(0, 0), 100.0 / 101, 1e-12);
  EXPECT_NEAR(f.mixture()[0].weight, 0.5, 1e-12);  // 1.1 each, rescaled
  EXPECT_NEAR(f.mixture()[1].weight, 0.5, 1e-12);
}

TEST(CufUpdate, OverlappingEvidencesAreFusedIntoOnePosterior) {
  Filter f(CufOptions{});
  f.setMixture({at(0.0)});
  f.update({at(50, 1, 0.1), at(51, 1, 0.1)});
  ASSERT_EQ(f.hypotheses(), 2u);
  EXPECT_NEAR(f.mixture()[1].mean.x(), 50.5, 1e-12);
  EXPECT_NEAR(f.mixture()[1].cov(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(f.mixture()[1].weight, 0.2 / 1.2, 1e-12);
}

TEST(CufUpdate, FusionCascadesUntilNoTwoPosteriorsConsent) {
  // A (0) and B (4.5) do not consent (4.5 / sqrt 2 > 3); C (2.25) consents with both,
  // fuses with A (the earlier of a tie), and A*C (1.125, variance 1/2) consents with B:
  // one posterior, the product of three unit Gaussians: mean 2.25, variance 1/3.
  Filter f(CufOptions{});
  f.setMixture({at(0.0, 1, 1), at(4.5, 1, 1), at(2.25, 1, 1)});
  f.update({});
  ASSERT_EQ(f.hypotheses(), 1u);
  EXPECT_NEAR(f.pose().x, 2.25, 1e-12);
  EXPECT_NEAR(f.mixture()[0].cov(0, 0), 1.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(f.mixture()[0].weight, 1.0);
}

TEST(CufUpdate, WeightsSumToOneAndNoTwoPosteriorsConsent) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-30.0, 30.0), w(0.05, 1.0), s(0.5, 3.0);
  CufOptions o;
  o.max_hypotheses = 1000;
  o.min_weight = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    CufMixture prior, evidence;
    for (int i = 0; i < 6; ++i) prior.push_back(gaussian(pos(rng), pos(rng), 0.0, {s(rng), s(rng), 0.2}, w(rng)));
    for (int i = 0; i < 4; ++i) evidence.push_back(gaussian(pos(rng), pos(rng), 0.0, {s(rng), s(rng), 0.2}, 0.1));
    Filter f(o);
    f.setMixture(prior);
    f.update(evidence);
    double sum = 0.0;
    for (const auto& g : f.mixture()) sum += g.weight;
    EXPECT_NEAR(sum, 1.0, 1e-12) << trial;
    for (size_t i = 0; i < f.hypotheses(); ++i) {
      if (i > 0) {
        EXPECT_GE(f.mixture()[i - 1].weight, f.mixture()[i].weight);
      }
      for (size_t j = i + 1; j < f.hypotheses(); ++j) {
        EXPECT_GE(Filter::consent(f.mixture()[i], f.mixture()[j]), o.consent_threshold) << trial;
      }
    }
  }
}

TEST(CufUpdate, PrunesBelowMinWeightAndCapsTheCount) {
  CufOptions o;
  o.min_weight = 0.1;
  Filter f(o);
  // 1 + 0.05 + 0.3 + 0.2 = 1.55: 0.05 / 1.55 < 0.1 is pruned, the rest rescaled over 1.5.
  f.setMixture({at(0, 1, 1.0), at(100, 1, 0.05), at(200, 1, 0.3)});
  f.update({at(300, 1, 0.2)});
  ASSERT_EQ(f.hypotheses(), 3u);
  EXPECT_NEAR(f.mixture()[0].weight, 1.0 / 1.5, 1e-12);
  EXPECT_EQ(f.mixture()[1].mean.x(), 200.0);
  EXPECT_NEAR(f.mixture()[1].weight, 0.3 / 1.5, 1e-12);
  EXPECT_EQ(f.mixture()[2].mean.x(), 300.0);
  EXPECT_NEAR(f.mixture()[2].weight, 0.2 / 1.5, 1e-12);

  o.min_weight = 0.0;
  o.max_hypotheses = 2;
  Filter g(o);
  g.setMixture({at(0, 1, 0.2), at(100, 1, 0.5), at(200, 1, 0.3)});
  g.update({at(300, 1, 0.4)});
  ASSERT_EQ(g.hypotheses(), 2u);
  EXPECT_EQ(g.mixture()[0].mean.x(), 100.0);
  EXPECT_EQ(g.mixture()[1].mean.x(), 300.0);
  EXPECT_NEAR(g.mixture()[0].weight, 5.0 / 9, 1e-12);

  // The heaviest survives even below min_weight.
  o.min_weight = 0.9;
  o.max_hypotheses = 10;
  Filter h(o);
  h.setMixture({at(0, 1, 1), at(100, 1, 1)});
  h.update({at(200, 1, 1)});
  ASSERT_EQ(h.hypotheses(), 1u);
  EXPECT_EQ(h.pose().x, 0.0);
  EXPECT_EQ(h.mixture()[0].weight, 1.0);
}

TEST(CufUpdate, EqualWeightsKeepTheirOrderOfIncorporation) {
  Filter f(CufOptions{});
  f.setMixture({at(30, 1, 0.25), at(-10, 1, 0.25), at(20, 1, 0.25)});
  f.update({at(0, 1, 0.25)});
  ASSERT_EQ(f.hypotheses(), 4u);
  EXPECT_EQ(f.mixture()[0].mean.x(), 30.0);
  EXPECT_EQ(f.mixture()[1].mean.x(), -10.0);
  EXPECT_EQ(f.mixture()[2].mean.x(), 20.0);
  EXPECT_EQ(f.mixture()[3].mean.x(), 0.0);
}

// ---------------------------------------------------------------- step

FrameInput frame(uint32_t t, uint32_t id, bool is_new, double vtrans, double vrot = 0.0, double dt = 1.0) {
  FrameInput in;
  in.frame = t;
  in.template_id = id;
  in.new_template = is_new;
  in.odo = {vtrans, vrot};
  in.dt = dt;
  return in;
}

TEST(CufStep, ANewTemplateRemembersTheEstimateAndARecognisedOneFusesWithIt) {
  CufOptions o = noiseless();
  o.initial_sigma_xy = 1.0;
  o.initial_sigma_theta = 1.0;
  Filter f(o);
  f.step(frame(0, 7, true, 0.0));
  ASSERT_NE(f.templatePose(7), nullptr);
  EXPECT_EQ(f.templatePose(7)->mean, Eigen::Vector3d::Zero());
  EXPECT_EQ(f.templatePose(7)->cov, Eigen::Matrix3d::Identity());
  EXPECT_EQ(f.hypotheses(), 1u);
  // Move 1 m (x decoupled from y, theta), then see template 7: evidence N(0, 1 + 2^2) in x.
  f.step(frame(1, 7, false, 1.0));
  ASSERT_EQ(f.hypotheses(), 1u);
  EXPECT_NEAR(f.pose().x, 1.0 - 1.0 / 6, 1e-12);
  EXPECT_NEAR(f.mixture()[0].cov(0, 0), 5.0 / 6, 1e-12);
  EXPECT_EQ(f.templatePose(7)->mean, Eigen::Vector3d::Zero());  // recognition does not re-learn
}

TEST(CufStep, BlankFramesAndNewTemplatesArePathIntegrationOnly) {
  Filter blank(CufOptions{}), learning(CufOptions{}), reference(CufOptions{});
  for (uint32_t t = 0; t < 200; ++t) {
    const double v = 2.0 + std::sin(t * 0.1), w = 0.3 * std::cos(t * 0.07);
    blank.step(frame(t, matching::kBlankTemplate, false, v, w, 0.1));
    learning.step(frame(t, t, true, v, w, 0.1));
    reference.predict({v, w}, 0.1);
  }
  EXPECT_EQ(blank.mixture()[0].mean, reference.mixture()[0].mean);
  EXPECT_EQ(learning.mixture()[0].mean, reference.mixture()[0].mean);
  EXPECT_EQ(learning.mixture()[0].cov, reference.mixture()[0].cov);
  EXPECT_EQ(learning.templatePose(199)->mean, reference.mixture()[0].mean);
}

TEST(CufStep, ARecognisedIdNeverLearntIsLearntInstead) {
  Filter f(CufOptions{});
  f.step(frame(0, 3, false, 1.0));
  ASSERT_NE(f.templatePose(3), nullptr);
  EXPECT_EQ(f.hypotheses(), 1u);
  EXPECT_NEAR(f.templatePose(3)->mean.x(), 1.0, 1e-12);
}

TEST(CufStep, NonFiniteOdometryOrNegativeDtIsAnInputError) {
  Filter f(CufOptions{});
  for (const FrameInput& in : {frame(4, 0, true, std::nan("")), frame(4, 0, true, 1.0, INFINITY),
                               frame(4, 0, true, 1.0, 0.0, -0.1)}) {
    try {
      f.step(in);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find("cuf: frame 4: odometry"), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------- the paper's 1-D example

// Section V-A: a robot drives 250 steps along x at 1 m per step and back.
// The odometry reads 0.1 m/s more than the true signed speed (1.1 out, -0.9
// back), so going back the estimate drifts from the places learnt going out. Templates are
// 5 m places, one set per direction (views differ when going back): a place
// is learnt on entry and recognised for its other 4 steps. Step 100 sees the
// outbound place at 30-35 m (perceptual aliasing); from step 300 on the robot
// recognises the outbound places it passes (the true revisit).
struct Snapshot {
  double true_x;
  CufMixture mixture;
  double odo;  // the odometry's displacement this step
};

std::vector<Snapshot> runOneDimensional() {
  Filter f(CufOptions{});
  std::map<std::pair<int, int>, uint32_t> ids;
  std::vector<Snapshot> out;
  double x = 0.0;
  for (uint32_t t = 0; t < 400; ++t) {
    const double v = t == 0 ? 0.0 : (t <= 250 ? 1.0 : -1.0);
    x += v;
    const double odo = t == 0 ? 0.0 : v + 0.1;
    std::pair<int, int> place{t <= 250 ? 0 : 1, static_cast<int>(std::floor(x / 5))};
    if (t == 100) place = {0, 6};
    if (t >= 300) place.first = 0;
    auto it = ids.find(place);
    const bool is_new = it == ids.end();
    const uint32_t id = is_new ? static_cast<uint32_t>(ids.size()) : it->second;
    if (is_new) ids[place] = id;
    f.step(frame(t, id, is_new, odo));
    EXPECT_EQ(f.mixture()[0].mean.y(), 0.0);
    EXPECT_EQ(f.mixture()[0].mean.z(), 0.0);
    out.push_back({x, f.mixture(), odo});
  }
  return out;
}

TEST(CufPaperExample, AFalseRecognitionNearStep100FadesWithoutSupport) {
  const std::vector<Snapshot> run = runOneDimensional();
  for (int t = 0; t < 100; ++t) ASSERT_EQ(run[t].mixture.size(), 1u) << t;
  // Step 100: the evidence at ~31 m is far from the estimate: kept additively, weight 0.1 of 1.1.
  ASSERT_EQ(run[100].mixture.size(), 2u);
  EXPECT_NEAR(run[100].mixture[0].mean.x(), 100.0, 2.0);
  EXPECT_NEAR(run[100].mixture[1].mean.x(), 31.0, 2.0);  // where the 30-35 m place was learnt
  EXPECT_NEAR(run[100].mixture[1].weight, 0.1 / 1.1, 1e-12);
  // Unsupported, it only moves with the odometry while each recognition of a
  // current place votes for the main hypothesis: its weight falls by 1.1 per vote.
  int t = 101;
  for (; run[t].mixture.size() == 2; ++t) {
    const CufGaussian& lost = run[t].mixture[1];
    EXPECT_NEAR(lost.mean.x(), run[t - 1].mixture[1].mean.x() + run[t].odo, 1e-9) << t;
    const double w = run[t - 1].mixture[1].weight;
    EXPECT_TRUE(std::abs(lost.weight - w) < 1e-12 || std::abs(lost.weight - w / 1.1) < 1e-12) << t;
    EXPECT_NEAR(run[t].mixture[0].mean.x(), run[t].true_x, 2.0) << t;  // the estimate stays right
  }
  EXPECT_GE(t, 125);  // it fades: 24 votes of 1.1 take 1/11 below 0.01
  EXPECT_LE(t, 135);
  for (; t < 300; ++t) ASSERT_EQ(run[t].mixture.size(), 1u) << t;
}

TEST(CufPaperExample, ATrueRevisitNearStep300RepeatedOutweighsTheOriginalHypothesis) {
  const std::vector<Snapshot> run = runOneDimensional();
  // Going back, the estimate has drifted from the places learnt going out.
  ASSERT_EQ(run[299].mixture.size(), 1u);
  EXPECT_GT(run[299].mixture[0].mean.x() - run[299].true_x, 5.0);
  ASSERT_EQ(run[300].mixture.size(), 2u);
  EXPECT_NEAR(run[300].mixture[1].weight, 0.1 / 1.1, 1e-12);
  EXPECT_NEAR(run[300].mixture[1].mean.x(), run[300].true_x, 2.0);
  // The new hypothesis gains a vote per step, the old one none: g' = (g + 0.1) / 1.1,
  // so the new one is the heaviest after 7 votes (1 - g = (10/11) / 1.1^k < 1/2).
  double old_x = run[300].mixture[0].mean.x();
  double g = 0.1 / 1.1;
  int switched = -1;
  for (int t = 301; t < 340; ++t) {
    ASSERT_EQ(run[t].mixture.size(), 2u) << t;
    g = (g + 0.1) / 1.1;
    old_x += run[t].odo;
    const size_t fresh = g > 0.5 ? 0 : 1;
    EXPECT_NEAR(run[t].mixture[fresh].weight, g, 1e-12) << t;
    EXPECT_NEAR(run[t].mixture[1 - fresh].mean.x(), old_x, 1e-9) << t;  // unsupported: odometry only
    const double err_fresh = std::abs(run[t].mixture[fresh].mean.x() - run[t].true_x);
    EXPECT_LT(err_fresh, 5.0) << t;
    EXPECT_LT(err_fresh + 3.0, std::abs(old_x - run[t].true_x)) << t;
    if (g > 0.5 && switched < 0) switched = t;
  }
  EXPECT_EQ(switched, 307);
  // The old hypothesis is pruned in the end and the estimate follows the revisit.
  EXPECT_EQ(run[399].mixture.size(), 1u);
  EXPECT_NEAR(run[399].mixture[0].mean.x(), run[399].true_x, 2.0);
}

// ---------------------------------------------------------------- long runs and determinism

bool finite(const CufMixture& m) {
  for (const auto& g : m) {
    if (!g.mean.allFinite() || !g.cov.allFinite() || !std::isfinite(g.weight)) return false;
  }
  return true;
}

TEST(CufLongRun, StationaryAndRecognisingForeverStaysFiniteAndBounded) {
  Filter f(CufOptions{});
  f.step(frame(0, 0, true, 0.0, 0.0, 0.1));
  const double bound = (f.templatePose(0)->cov.trace() + 2 * 4.0 + 0.09);  // remembered + evidence
  for (uint32_t t = 1; t < 100000; ++t) {
    f.step(frame(t, 0, false, 0.0, 0.0, 0.1));
    if (t % 1000 == 0) {
      ASSERT_TRUE(finite(f.mixture())) << t;
      ASSERT_LE(f.mixture()[0].cov.trace(), bound) << t;
    }
  }
  EXPECT_EQ(f.hypotheses(), 1u);
  EXPECT_EQ(f.pose().x, 0.0);
  EXPECT_EQ(f.pose().theta, 0.0);
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(f.mixture()[0].cov).info(), Eigen::Success);
}

TEST(CufLongRun, StationaryWithoutViewsGrowsTheCovarianceLinearlyAndFinitely) {
  Filter f(CufOptions{});
  const double v0 = f.mixture()[0].cov(0, 0);
  for (uint32_t t = 0; t < 100000; ++t) f.step(frame(t, matching::kBlankTemplate, false, 0.0, 0.0, 0.1));
  ASSERT_TRUE(finite(f.mixture()));
  EXPECT_NEAR(f.mixture()[0].cov(0, 0), v0 + 0.01 * 0.01 * 10000.0, 1e-9);
  EXPECT_EQ(f.pose().x, 0.0);
}

// (The position variance may shrink on a curve, as heading errors partly
// cancel; the heading variance only grows.)
TEST(CufLongRun, DrivingWithoutRecognitionStaysFiniteAndTheHeadingVarianceGrows) {
  Filter f(CufOptions{});
  double x = 0, y = 0, theta = 0, var_theta = f.mixture()[0].cov(2, 2);
  for (uint32_t t = 0; t < 100000; ++t) {
    const double v = 10.0, w = 0.3 * std::sin(t * 0.001);
    f.step(frame(t, t % 3 ? matching::kBlankTemplate : t, t % 3 == 0, v, w, 0.1));
    theta = wrapAngle(theta + w * 0.1);
    x += v * 0.1 * std::cos(theta);
    y += v * 0.1 * std::sin(theta);
    if (t % 1000 == 0) {
      ASSERT_TRUE(finite(f.mixture())) << t;
      ASSERT_GT(f.mixture()[0].cov(2, 2), var_theta) << t;
      var_theta = f.mixture()[0].cov(2, 2);
      ASSERT_EQ(Eigen::LLT<Eigen::Matrix3d>(f.mixture()[0].cov).info(), Eigen::Success) << t;
    }
  }
  EXPECT_EQ(f.hypotheses(), 1u);
  EXPECT_NEAR(f.pose().x, x, 1e-6);
  EXPECT_NEAR(f.pose().y, y, 1e-6);
  EXPECT_NEAR(f.pose().theta, theta, 1e-9);
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(f.mixture()[0].cov).info(), Eigen::Success);
}

TEST(CufLongRun, SameInputsGiveTheSameBytes) {
  const std::vector<Snapshot> a = runOneDimensional(), b = runOneDimensional();
  ASSERT_EQ(a.size(), b.size());
  for (size_t t = 0; t < a.size(); ++t) {
    ASSERT_EQ(a[t].mixture.size(), b[t].mixture.size());
    for (size_t i = 0; i < a[t].mixture.size(); ++i) {
      EXPECT_EQ(std::memcmp(&a[t].mixture[i], &b[t].mixture[i], sizeof(CufGaussian)), 0) << t;
    }
  }
}

// ---------------------------------------------------------------- the Backend face

TEST(CufBackend, CreatedByNameWithItsOptionsResolved) {
  auto b = Backend::create("cuf", Json{{"consent_threshold", 2.5}, {"max_hypotheses", 4}}, "cfg.json");
  EXPECT_EQ(b->name(), "cuf");
  const Json j = b->resolvedOptions();
  EXPECT_EQ(j["consent_threshold"], 2.5);
  EXPECT_EQ(j["max_hypotheses"], 4);
  EXPECT_EQ(j["min_weight"], 0.01);
  EXPECT_EQ(optionsToJson(optionsFromJson<CufOptions>(j, "again")), j);
}

std::string createError(const Json& options) {
  try {
    Backend::create("cuf", options, "cfg.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

TEST(CufBackend, BadOptionsAreConfigErrorsNamingTheKey) {
  EXPECT_EQ(createError({{"evidence_sigma_xy", 0.0}}),
            "cfg.json: key 'evidence_sigma_xy' = 0.0 must be positive and at most 1000000.0");
  EXPECT_EQ(createError({{"consent_threshold", -1.0}}),
            "cfg.json: key 'consent_threshold' = -1.0 must be positive and at most 1000000.0");
  EXPECT_EQ(createError({{"min_weight", 1.5}}), "cfg.json: key 'min_weight' = 1.5 is out of range [0.0, 1.0]");
  EXPECT_EQ(createError({{"max_hypotheses", 0}}), "cfg.json: key 'max_hypotheses' = 0 is out of range [1, 1000]");
  EXPECT_EQ(createError({{"sigma_trans_per_m", -0.1}}),
            "cfg.json: key 'sigma_trans_per_m' = -0.1 is out of range [0.0, 1000.0]");
  EXPECT_NE(createError({{"consent", 3}}).find("unknown key 'consent'; valid keys: consent_threshold,"),
            std::string::npos);
}

TEST(CufBackend, ImageIsTheXYDensityBrightestAtTheHeaviestMean) {
  CufOptions o;
  o.image_size = 64;
  Filter f(o);
  f.setMixture({gaussian(0, 0, 0, {1, 1, 0.1}, 0.75), gaussian(10, 0, 2, {1, 1, 0.1}, 0.25)});
  // Extent: x in [-3, 13], y in [-3, 3]: a 16 m square centred on (5, 0), 0.25 m cells.
  const Filter::ImageExtent e = f.imageExtent();
  EXPECT_NEAR(e.cell, 0.25, 1e-12);
  EXPECT_NEAR(e.x0, -3.0, 1e-12);
  EXPECT_NEAR(e.y0, -8.0, 1e-12);
  const cv::Mat1b img = f.image();
  ASSERT_EQ(img.rows, 64);
  ASSERT_EQ(img.cols, 64);
  double max = 0;
  cv::Point where;
  cv::minMaxLoc(img, nullptr, &max, nullptr, &where);
  EXPECT_EQ(max, 255.0);
  EXPECT_NEAR(e.x0 + (where.x + 0.5) * e.cell, 0.0, e.cell);  // x across
  EXPECT_NEAR(e.y0 + (where.y + 0.5) * e.cell, 0.0, e.cell);  // y down
  // The second peak (column 51, row 31: offsets like the first's): a third as high.
  EXPECT_NEAR(img(31, 51), 85, 2);
  EXPECT_LT(img(0, 0), 1);
}

}  // namespace
}  // namespace ratvision::slam
