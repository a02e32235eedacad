// The LSH index (matching/flann_lsh.h): with every bucket probed it is the
// exact k nearest distinct rows (against a plain sort of the test's own);
// the id limit; tables that depend on the seed alone, whatever the thread
// or the state of its cv::theRNG(), which is left as it was.
#include "matching/flann_lsh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "common/error.h"
#include "test_features.h"

namespace ratvision::matching {
namespace {

using Found = std::vector<std::vector<LshNeighbour>>;

// Rows with many equal distances: random rows, each one stored twice, and
// rows of the first n bits set (distances between those are differences of n).
cv::Mat tiedRows(std::mt19937& rng) {
  cv::Mat rows = testing::rowsWithBits({0, 3, 3, 5, 8, 8, 8, 11});
  const cv::Mat r = testing::randomRows(rng, 8);
  rows.push_back(r);
  rows.push_back(r);
  return rows;
}

Found knnOf(const FlannLsh& lsh, const cv::Mat& queries, size_t k, size_t limit) {
  return lsh.knn(queries.ptr<uint8_t>(), static_cast<size_t>(queries.rows), k, limit);
}

// The plain reference: every stored row's distance, sorted by (distance, id).
std::vector<std::pair<int, uint32_t>> plainNearest(const cv::Mat& stored, const cv::Mat& queries, int q,
                                                   size_t k, size_t limit) {
  std::vector<std::pair<int, uint32_t>> all;
  for (int i = 0; i < stored.rows && static_cast<size_t>(i) < limit; ++i)
    all.emplace_back(testing::plainHamming(queries, q, stored, i), static_cast<uint32_t>(i));
  std::sort(all.begin(), all.end());
  all.resize(std::min(k, all.size()));
  return all;
}

TEST(FlannLsh, EveryBucketProbedIsTheExactKNearestDistinctRows) {
  // 3-bit keys with multi-probe level 3 visit all 8 buckets of each of the
  // 3 tables: every stored row is a candidate three times, and the answer
  // must be the k nearest distinct rows, ties by lowest id.
  std::mt19937 rng(31);
  const cv::Mat stored = tiedRows(rng);
  cv::Mat queries = testing::rowsWithBits({0, 4, 8, 20});
  queries.push_back(stored.row(12));
  FlannLsh lsh(LshParams{3, 3, 3, 0});
  lsh.add(stored.ptr<uint8_t>(), static_cast<size_t>(stored.rows));
  ASSERT_EQ(lsh.size(), 24u);
  for (size_t limit : {24, 10, 3}) {
    for (size_t k : {1, 4, 6}) {
      const Found found = knnOf(lsh, queries, k, limit);
      ASSERT_EQ(found.size(), 5u);
      for (int q = 0; q < queries.rows; ++q) {
        const auto want = plainNearest(stored, queries, q, k, limit);
        ASSERT_EQ(found[q].size(), want.size()) << "query " << q << " k " << k << " limit " << limit;
        for (size_t i = 0; i < want.size(); ++i) {
          EXPECT_EQ(found[q][i].distance, want[i].first) << q << " " << i;
          EXPECT_EQ(found[q][i].id, want[i].second) << q << " " << i;
        }
      }
    }
  }
  // Hand-checked case: the query of 4 bits set has rows 1, 2 (3 bits) at
  // distance 1 and row 3 (5 bits) at 1 too; then row 0 (0 bits) at 4.
  const Found found = knnOf(lsh, queries, 4, 24);
  ASSERT_EQ(found[1].size(), 4u);
  EXPECT_EQ(found[1][0].id, 1u);
  EXPECT_EQ(found[1][1].id, 2u);
  EXPECT_EQ(found[1][2].id, 3u);
  EXPECT_EQ(found[1][3].id, 0u);
  EXPECT_EQ(found[1][3].distance, 4);
}

TEST(FlannLsh, TheLimitGivesTheAnswerOfAnIndexOfTheEarlierRowsAlone) {
  // Same seed, same tables: rows at or beyond the limit are never looked at.
  std::mt19937 rng(32);
  const cv::Mat stored = testing::randomRows(rng, 400);
  cv::Mat queries;
  for (int i = 0; i < 400; i += 9) queries.push_back(stored.row(i));
  for (int i = 0; i < queries.rows; ++i)
    for (int b = 0; b < 12; ++b) queries.at<uint8_t>(i, (b * 7 + i) % 32) ^= static_cast<uint8_t>(1u << (b % 8));
  FlannLsh all(LshParams{4, 12, 1, 3}), first(LshParams{4, 12, 1, 3});
  all.add(stored.ptr<uint8_t>(), 400);
  first.add(stored.ptr<uint8_t>(), 150);
  const Found a = knnOf(all, queries, 4, 150), f = knnOf(first, queries, 4, 400);
  size_t found = 0;
  for (int q = 0; q < queries.rows; ++q) {
    ASSERT_EQ(a[q].size(), f[q].size()) << q;
    for (size_t i = 0; i < a[q].size(); ++i) {
      EXPECT_EQ(a[q][i].id, f[q][i].id) << q;
      EXPECT_LT(a[q][i].id, 150u) << q;
    }
    found += !a[q].empty() && a[q][0].distance <= 12;
  }
  EXPECT_EQ(found, 17u);  // the 17 queries made from rows 0, 9, ..., 144 find their source
}

// 300 random rows, and queries 20 bits from 40 of them: which source rows
// are found depends on the key bits, so on the seed.
struct Probe {
  cv::Mat stored, queries;
};
Probe probe() {
  std::mt19937 rng(33);
  Probe p{testing::randomRows(rng, 300), cv::Mat()};
  std::uniform_int_distribution<int> bit(0, 255);
  for (int i = 0; i < 300; i += 7) {
    cv::Mat r = p.stored.row(i).clone();
    for (int b = 0; b < 20; ++b) {
      const int x = bit(rng);
      r.at<uint8_t>(0, x / 8) ^= static_cast<uint8_t>(1u << (x % 8));
    }
    p.queries.push_back(r);
  }
  return p;
}

std::vector<std::vector<uint32_t>> idsWithSeed(const Probe& p, int seed) {
  FlannLsh lsh(LshParams{1, 16, 0, seed});
  lsh.add(p.stored.ptr<uint8_t>(), static_cast<size_t>(p.stored.rows));
  std::vector<std::vector<uint32_t>> ids;
  for (const auto& n : knnOf(lsh, p.queries, 2, 300)) {
    ids.emplace_back();
    for (const LshNeighbour& x : n) ids.back().push_back(x.id);
  }
  return ids;
}

TEST(FlannLsh, TheTablesDependOnTheSeedAlone) {
  const Probe p = probe();
  cv::setRNGSeed(1234);
  const auto a = idsWithSeed(p, 5);
  cv::theRNG().next();  // whatever state the thread's generator is in
  const auto b = idsWithSeed(p, 5);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, idsWithSeed(p, 6));  // another seed draws other key bits
  size_t found = 0;
  for (const auto& ids : a) found += !ids.empty();
  EXPECT_GT(found, 0u);
  EXPECT_LT(found, a.size());  // 16 of 256 bits: some sources share no bucket
}

TEST(FlannLsh, TheCallingThreadsGeneratorIsLeftAsItWas) {
  cv::setRNGSeed(42);
  const uint64_t untouched = cv::theRNG().next();
  cv::setRNGSeed(42);
  const FlannLsh lsh(LshParams{4, 12, 0, 7});
  EXPECT_EQ(cv::theRNG().next(), untouched);
}

TEST(FlannLsh, TablesMadeOnOtherThreadsAreTheSame) {
  // cv::theRNG() is per thread: two threads making indexes at once, one
  // with its generator advanced first, get this thread's tables.
  const Probe p = probe();
  const auto here = idsWithSeed(p, 9);
  std::vector<std::vector<uint32_t>> there[2];
  std::thread t0([&] { there[0] = idsWithSeed(p, 9); });
  std::thread t1([&] {
    cv::setRNGSeed(77);
    cv::theRNG().next();
    there[1] = idsWithSeed(p, 9);
  });
  t0.join();
  t1.join();
  EXPECT_EQ(there[0], here);
  EXPECT_EQ(there[1], here);
}

TEST(FlannLsh, BadParametersAreAConfigError) {
  EXPECT_THROW(FlannLsh(LshParams{0, 12, 0, 0}), Error);
  EXPECT_THROW(FlannLsh(LshParams{1, 33, 0, 0}), Error);
  EXPECT_THROW(FlannLsh(LshParams{1, 0, 0, 0}), Error);
  EXPECT_THROW(FlannLsh(LshParams{1, 2, 3, 0}), Error);
  EXPECT_NO_THROW(FlannLsh(LshParams{1, 32, 0, 0}));
}

}  // namespace
}  // namespace ratvision::matching
