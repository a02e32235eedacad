// The match count and distance formula on sets whose Hamming distances are
// known by construction, the boundaries of the ratio test, the distance cap,
// the mutual check's ties and the geometric check's minimum, and agreement
// with a plain reference loop of the test's own (tests/orb/test_features.h).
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

TEST(FeatureMatching, RatioTestIsStrict) {
  // Ratio 0.75 (exact in binary). Query row 0 bits against stored rows of 3
  // and 4 bits: d1 = 3, d2 = 4, 3 < 0.75 * 4 = 3 is false -> rejected. With
  // stored rows of 3 and 5 bits: 3 < 3.75 -> accepted.
  const cv::Mat query = rowsWithBits({0});
  EXPECT_TRUE(matchFeatures(query, rowsWithBits({3, 4}), mode(0.75, false)).empty());
  const auto m = matchFeatures(query, rowsWithBits({5, 3}), mode(0.75, false));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].trainIdx, 1);
  EXPECT_FLOAT_EQ(m[0].distance, 3.f);
  // Ratio 1 is no ratio test at all: d1 == d2 passes (mutual decides).
  EXPECT_EQ(matchFeatures(query, rowsWithBits({3, 3}), mode(1.0, true)).size(), 1u);
}

TEST(FeatureMatching, DistanceCapIsInclusive) {
  // q1 -> s2 is 56 bits (table above): a cap of 56 keeps it, 55 drops it.
  FeatureMatching capped = mode(1.0, true);
  capped.max_hamming = 56;
  EXPECT_EQ(matchFeatures(kQuery, kStored, capped).size(), 3u);
  capped.max_hamming = 55;
  EXPECT_EQ(matchFeatures(kQuery, kStored, capped).size(), 2u);
  // Cap 0: only identical rows match.
  capped.max_hamming = 0;
  EXPECT_EQ(matchFeatures(rowsWithBits({7, 9}), rowsWithBits({7, 10}), capped).size(), 1u);
}

TEST(FeatureMatching, MutualTiesGoToTheLowestQueryRow) {
  // Two identical query rows, one stored row: the stored row's nearest query
  // row is the first, so only query row 0 is a mutual match.
  const auto m = matchFeatures(rowsWithBits({5, 5}), rowsWithBits({5}), mode(1.0, true));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].queryIdx, 0);
  EXPECT_EQ(m[0].trainIdx, 0);
  // Without the mutual check both take it.
  EXPECT_EQ(matchFeatures(rowsWithBits({5, 5}), rowsWithBits({5}), mode(0.9, false)).size(), 2u);
}

TEST(FeatureMatching, GeometricCheckNeedsEightMatches) {
  // Points moved by one translation are consistent with a fundamental
  // matrix: 8 matches (the minimum) give 8 inliers; 7 give none.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> pos(0, 300);
  std::vector<cv::Point2f> a, b;
  std::vector<cv::DMatch> matches;
  for (int i = 0; i < 8; ++i) {
    a.emplace_back(pos(rng), pos(rng));
    b.push_back(a.back() + cv::Point2f(5.f, 3.f));
    matches.emplace_back(i, i, 0.f);
  }
  EXPECT_EQ(geometricInliers(a, b, matches, 3.0), 8u);
  matches.pop_back();
  EXPECT_EQ(geometricInliers(a, b, matches, 3.0), 0u);
}

TEST(FeatureMatching, AgreesWithAPlainReferenceLoop) {
  // Noisy copies of 60 stored rows among random ones: counts between none
  // and most, so the rule's every branch decides some rows.
  std::mt19937 rng(7);
  const auto base = testing::featureSet(testing::randomRows(rng, 120));
  size_t total = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const auto q = testing::perturb(base, rng, 20 + 10 * trial, 0.3);
    const cv::Mat s = testing::randomRows(rng, 40 + trial * 13);
    cv::Mat stored;
    cv::vconcat(s, base.descriptors.rowRange(0, 60), stored);
    for (auto [ratio, mutual] : {std::pair{0.8, true}, {0.8, false}, {1.0, true}, {0.7, true}}) {
      for (int max_hamming : {40, 64}) {
        FeatureMatching m = mode(ratio, mutual);
        m.max_hamming = max_hamming;
        const size_t want = testing::plainMatchCount(q.descriptors, stored, ratio, mutual, max_hamming);
        EXPECT_EQ(matchFeatures(q.descriptors, stored, m).size(), want)
            << "trial " << trial << " ratio " << ratio << " mutual " << mutual << " max " << max_hamming;
        total += want;
      }
    }
  }
  EXPECT_GT(total, 100u);  // the sets do match: the comparison is not 0 == 0
}

}  // namespace
}  // namespace ratvision::matching
