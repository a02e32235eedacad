// The match count and distance formula on sets whose Hamming distances are
// known by construction, and against a plain reference loop.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/error.h"
#include "matching/feature_matching.h"
#include "test_features.h"

namespace ratvision::matching {
namespace {
using descriptors::FeatureMatching;
using testing::rowsWithBits;

FeatureMatching mode(double ratio, bool mutual) {
  FeatureMatching m;
  m.ratio = ratio;
  m.mutual = mutual;
  return m;
}

// Query rows: 0, 256, 10 and 3 low bits set; stored rows: 1, 2, 200 and 190.
// Hamming distances (rows query, columns stored):
//   q0:   1   2 200 190   nearest s0, d1/d2 = 1/2
//   q1: 255 254  56  66   nearest s2, 56/66 = 0.848
//   q2:   9   8 190 180   nearest s1, 8/9 = 0.889
//   q3:   2   1 197 187   nearest s1, 1/2
// Nearest query per stored row: s0 <- q0, s1 <- q3, s2 <- q1, s3 <- q1.
// So mutual: q0, q1, q3 (q2's s1 prefers q3); ratio 0.8: q0, q3;
// ratio 0.9: all four.
const cv::Mat kQuery = rowsWithBits({0, 256, 10, 3});
const cv::Mat kStored = rowsWithBits({1, 2, 200, 190});

TEST(FeatureMatching, HammingOfKnownRows) {
  EXPECT_EQ(hamming32(kQuery.ptr(1), kStored.ptr(2)), 56);
  EXPECT_EQ(hamming32(kQuery.ptr(2), kStored.ptr(3)), 180);
  EXPECT_EQ(hamming32(kQuery.ptr(0), kQuery.ptr(1)), 256);
}

TEST(FeatureMatching, MutualRatioAndBothCountedByHand) {
  auto ids = [](const std::vector<cv::DMatch>& ms) {
    std::vector<std::pair<int, int>> out;
    for (const auto& m : ms) out.emplace_back(m.queryIdx, m.trainIdx);
    return out;
  };
  using P = std::vector<std::pair<int, int>>;
  EXPECT_EQ(ids(matchFeatures(kQuery, kStored, mode(1.0, true))), (P{{0, 0}, {1, 2}, {3, 1}}));
  EXPECT_EQ(ids(matchFeatures(kQuery, kStored, mode(0.8, false))), (P{{0, 0}, {3, 1}}));
  EXPECT_EQ(ids(matchFeatures(kQuery, kStored, mode(0.8, true))), (P{{0, 0}, {3, 1}}));
  EXPECT_EQ(ids(matchFeatures(kQuery, kStored, mode(0.9, false))), (P{{0, 0}, {1, 2}, {2, 1}, {3, 1}}));
  EXPECT_EQ(ids(matchFeatures(kQuery, kStored, mode(0.9, true))), (P{{0, 0}, {1, 2}, {3, 1}}));
  // A distance cap of 50 bits drops q1 -> s2 (56 bits).
  FeatureMatching capped = mode(1.0, true);
  capped.max_hamming = 50;
  EXPECT_EQ(ids(matchFeatures(kQuery, kStored, capped)), (P{{0, 0}, {3, 1}}));
  const auto ms = matchFeatures(kQuery, kStored, mode(1.0, true));
  EXPECT_FLOAT_EQ(ms[1].distance, 56.f);
}

TEST(FeatureMatching, DistanceFormula) {
  EXPECT_DOUBLE_EQ(featureDistance(3, 4, 4), 0.25);  // the mutual count above
  EXPECT_DOUBLE_EQ(featureDistance(2, 4, 4), 0.5);
  EXPECT_DOUBLE_EQ(featureDistance(3, 4, 9), 0.5);   // 1 - 3 / sqrt(36)
  EXPECT_DOUBLE_EQ(featureDistance(5, 4, 500), 1.0 - 5.0 / std::sqrt(2000.0));
  EXPECT_DOUBLE_EQ(featureDistance(4, 1, 4), 0.0);   // more matches than sqrt: clamped
  EXPECT_DOUBLE_EQ(featureDistance(0, 0, 5), 1.0);
  EXPECT_DOUBLE_EQ(featureDistance(0, 5, 0), 1.0);
  EXPECT_DOUBLE_EQ(featureDistance(0, 7, 7), 1.0);
}

TEST(FeatureMatching, TiesGoToTheLowestIndexAndFailTheRatio) {
  // Two identical stored rows: nearest is the first; d1 == d2 fails any ratio < 1.
  const cv::Mat stored = rowsWithBits({5, 5});
  const cv::Mat query = rowsWithBits({5});
  auto m = matchFeatures(query, stored, mode(1.0, true));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].trainIdx, 0);
  EXPECT_TRUE(matchFeatures(query, stored, mode(0.99, false)).empty());
  // A single stored row has no second neighbour: the ratio test passes.
  EXPECT_EQ(matchFeatures(query, rowsWithBits({9}), mode(0.5, false)).size(), 1u);
  // ...but a far single row is no match: a tiny template cannot match everything.
  EXPECT_TRUE(matchFeatures(query, rowsWithBits({200}), mode(0.5, true)).empty());
}

TEST(FeatureMatching, EmptySetsGiveNoMatches) {
  const cv::Mat empty(0, 32, CV_8UC1);
  EXPECT_TRUE(matchFeatures(empty, kStored, mode(0.8, true)).empty());
  EXPECT_TRUE(matchFeatures(kQuery, empty, mode(0.8, true)).empty());
  EXPECT_TRUE(matchFeatures(cv::Mat(), cv::Mat(), mode(0.8, true)).empty());
}

TEST(FeatureMatching, WrongRowsAreAnInputError) {
  EXPECT_THROW(matchFeatures(cv::Mat(3, 16, CV_8UC1, cv::Scalar(0)), kStored, mode(0.8, true)), Error);
  EXPECT_THROW(matchFeatures(kQuery, cv::Mat(3, 32, CV_32FC1, cv::Scalar(0)), mode(0.8, true)), Error);
}

// A plain transcription of the rule with cv::norm, for random sets.
size_t referenceCount(const cv::Mat& q, const cv::Mat& s, double ratio, bool mutual) {
  size_t count = 0;
  for (int i = 0; i < q.rows; ++i) {
    int best = -1;
    double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
    for (int j = 0; j < s.rows; ++j) {
      const double d = cv::norm(q.row(i), s.row(j), cv::NORM_HAMMING);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        best = j;
      } else if (d < d2) {
        d2 = d;
      }
    }
    if (ratio < 1 && std::isfinite(d2) && !(d1 < ratio * d2)) continue;
    if (d1 > 64) continue;
    if (mutual) {
      int back = -1;
      double db = std::numeric_limits<double>::infinity();
      for (int k = 0; k < q.rows; ++k) {
        const double d = cv::norm(q.row(k), s.row(best), cv::NORM_HAMMING);
        if (d < db) {
          db = d;
          back = k;
        }
      }
      if (back != i) continue;
    }
    ++count;
  }
  return count;
}

TEST(FeatureMatching, AgreesWithAPlainReferenceLoop) {
  std::mt19937 rng(7);
  const auto base = testing::featureSet(testing::randomRows(rng, 120));
  for (int trial = 0; trial < 6; ++trial) {
    const auto q = testing::perturb(base, rng, 20 + 10 * trial, 0.3);
    const cv::Mat s = testing::randomRows(rng, 40 + trial * 13);
    cv::Mat stored;
    cv::vconcat(s, base.descriptors.rowRange(0, 60), stored);
    for (auto [ratio, mutual] : {std::pair{0.8, true}, {0.8, false}, {1.0, true}, {0.7, true}}) {
      EXPECT_EQ(matchFeatures(q.descriptors, stored, mode(ratio, mutual)).size(),
                referenceCount(q.descriptors, stored, ratio, mutual))
          << "trial " << trial << " ratio " << ratio << " mutual " << mutual;
    }
  }
}

}  // namespace
}  // namespace ratvision::matching
