// The sequence stage must not score a broken difference matrix well: a
// matrix without information (random, or the same distance everywhere)
// scores at chance or below under every method, while a planted path
// scores near 1 (docs/sequence.md, "Degenerate cases").
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "datasets/ground_truth.h"
#include "eval/metrics.h"
#include "matching/sequence.h"

namespace {

using namespace ratvision;

constexpr size_t kRefs = 300, kQueries = 300;

// Query j's true place is reference j (hard), +-2 soft.
datasets::GroundTruth diagonal() {
  datasets::GroundTruth gt(kQueries, kRefs);
  for (uint32_t q = 0; q < kQueries; ++q)
    for (int d = -2; d <= 2; ++d) {
      const int r = static_cast<int>(q) + d;
      if (r >= 0 && r < static_cast<int>(kRefs)) gt.add(q, static_cast<uint32_t>(r), d == 0);
    }
  return gt;
}

eval::RetrievalMetrics score(const std::string& method, const std::vector<std::vector<double>>& d) {
  matching::SequenceOptions o;
  o.method = method;
  if (method != "openseqslam") o.ds = 15;
  matching::SequenceMatcher m(o, {kRefs, kQueries, false, 0}, 30);
  for (const auto& c : d) m.addColumn(c);
  std::vector<matching::QueryMatches> qm;
  for (auto& s : m.finish()) qm.push_back(std::move(s.matches));
  return eval::evaluateRetrieval(qm, diagonal(), o.threshold, 25);
}

std::vector<std::vector<double>> matrix(double path_depth, bool random, uint32_t seed = 5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> d(kQueries, std::vector<double>(kRefs, 1.0));
  for (size_t j = 0; j < kQueries; ++j)
    for (size_t i = 0; i < kRefs; ++i) d[j][i] = (random ? u(rng) : 0.7) - (i == j ? path_depth : 0.0);
  return d;
}

// A chance alignment of a few columns' minima persists along its diagonal
// for about ds queries (the windows overlap), so one matrix's queries are
// not independent: R@1 is averaged over 8 matrices.
TEST(SequenceMetrics, ARandomMatrixScoresAtChance) {
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    double auc = 0.0, r1 = 0.0, chance_r1 = 0.0;
    for (uint32_t seed = 1; seed <= 8; ++seed) {
      const eval::RetrievalMetrics r = score(method, matrix(0.0, true, seed));
      auc += r.auc / 8;
      r1 += r.recall_at_1 / 8;
      chance_r1 += r.chance.recall_at_1 / 8;
    }
    EXPECT_LT(auc, 0.03) << method;
    EXPECT_LT(r1, chance_r1 + 0.015) << method;
  }
}

TEST(SequenceMetrics, TheSameDistanceEverywhereScoresNothing) {
  // Flat columns enhance to 0 (0.7 is not a sum of 11 0.7s divided by 11 in
  // doubles: the mean alone would leave rounding noise as contrast); every
  // sum ties, no rival is distinct: every score is 1.
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    const eval::RetrievalMetrics r = score(method, matrix(0.0, false));
    EXPECT_LT(r.auc, 0.02) << method;
    EXPECT_LT(r.recall_at_1, 0.02) << method;
    EXPECT_EQ(r.precision_at_threshold, 0.0) << method;  // nothing is claimed below 0.9
  }
}

TEST(SequenceMetrics, APlantedPathScoresNearlyPerfect) {
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    const eval::RetrievalMetrics r = score(method, matrix(0.6, true));
    EXPECT_GT(r.auc, 0.9) << method;
    EXPECT_GT(r.recall_at_1, 0.9) << method;
  }
}

}  // namespace
