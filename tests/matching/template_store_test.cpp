#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "matching/template_store.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;
using descriptors::ShiftedSad;

DenseDescriptor randomDescriptor(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DenseDescriptor d{rows, cols, {}};
  for (int i = 0; i < rows * cols; ++i) d.values.push_back(u(rng));
  return d;
}

// The formula written out plainly: mean absolute difference of the query's
// central columns against the stored columns at each offset.
Match reference(const DenseDescriptor& q, const DenseDescriptor& t, const ShiftedSad& c) {
  Match best{0, std::numeric_limits<double>::infinity(), 0};
  const int X = q.cols, Y = q.rows;
  const int offsets = c.panoramic ? X : 2 * c.shift + 1;
  for (int o = 0; o < offsets; o += c.step) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < Y; ++y) {
      if (c.panoramic) {
        for (int x = 0; x < X; ++x, ++n) sum += std::abs(q.values[y * X + x] - t.values[y * X + (x + o) % X]);
      } else {
        for (int j = 0; j < X - 2 * c.shift; ++j, ++n)
          sum += std::abs(q.values[y * X + c.shift + j] - t.values[y * X + o + j]);
      }
    }
    if (sum / n < best.error) best = {0, sum / n, c.panoramic ? o : o - c.shift};
  }
  return best;
}

TEST(TemplateStore, HandComputedShiftedSad) {
  // X = 5, s = 1: query columns 1..3 = (2, 3, 4) against stored offsets
  // 0: (1, 2, 3) -> 1, 1: (2, 3, 4) -> 0 ... stored = 1 2 3 4 9.
  ShiftedSad c{1, 1, false, 1.0};
  TemplateStore store(1, 5, c, StorePath::kExact);
  store.add({1, 5, {0.1, 0.2, 0.3, 0.4, 0.9}});
  auto q = store.prepare({1, 5, {0.0, 0.2, 0.3, 0.4, 0.0}});
  Match m = store.compare(q, 0);
  EXPECT_NEAR(m.error, 0.0, 1e-15);
  EXPECT_EQ(m.shift, 0);
  auto q2 = store.prepare({1, 5, {0.0, 0.1, 0.2, 0.3, 0.0}});  // best at offset 0: shift -1
  m = store.compare(q2, 0);
  EXPECT_EQ(m.shift, -1);
  EXPECT_NEAR(m.error, 0.0, 1e-15);
  auto q3 = store.prepare({1, 5, {0.0, 0.5, 0.5, 0.5, 0.0}});
  // offsets: |.5-.1|+|.5-.2|+|.5-.3| = .9; .6; |.5-.3|+|.5-.4|+|.5-.9| = .7
  m = store.compare(q3, 0);
  EXPECT_EQ(m.shift, 0);
  EXPECT_NEAR(m.error, 0.6 / 3, 1e-12);
}

TEST(TemplateStore, ExactPathAgreesWithThePlainFormula) {
  std::mt19937 rng(5);
  for (ShiftedSad c : {ShiftedSad{5, 1, false, 1.0}, ShiftedSad{4, 2, false, 1.0}, ShiftedSad{0, 1, true, 1.0},
                       ShiftedSad{0, 3, true, 1.0}}) {
    TemplateStore store(10, 60, c, StorePath::kExact);
    std::vector<DenseDescriptor> stored;
    for (int i = 0; i < 20; ++i) {
      stored.push_back(randomDescriptor(10, 60, rng));
      store.add(stored.back());
    }
    DenseDescriptor q = randomDescriptor(10, 60, rng);
    auto pq = store.prepare(q);
    auto all = store.compareAll(pq, 20);
    for (int i = 0; i < 20; ++i) {
      Match r = reference(q, stored[i], c);
      EXPECT_NEAR(all[i].error, r.error, 1e-12);
      EXPECT_EQ(all[i].shift, r.shift);
    }
  }
}

TEST(TemplateStore, FastPathIsTheQuantisedFormula) {
  std::mt19937 rng(6);
  for (ShiftedSad c : {ShiftedSad{5, 1, false, 1.0}, ShiftedSad{3, 1, true, 1.0}}) {
    TemplateStore exact(10, 60, c, StorePath::kExact), fast(10, 60, c, StorePath::kFast);
    std::vector<DenseDescriptor> stored;
    for (int i = 0; i < 30; ++i) {
      // Values on the 8-bit grid quantise without loss, so both paths agree.
      DenseDescriptor d = randomDescriptor(10, 60, rng);
      for (double& v : d.values) v = std::round(v * 255) / 255;
      exact.add(d);
      fast.add(d);
    }
    DenseDescriptor q = randomDescriptor(10, 60, rng);
    for (double& v : q.values) v = std::round(v * 255) / 255;
    auto e = exact.compareAll(exact.prepare(q), 30);
    auto f = fast.compareAll(fast.prepare(q), 30);
    for (int i = 0; i < 30; ++i) {
      EXPECT_NEAR(e[i].error, f[i].error, 1e-9);
      EXPECT_EQ(e[i].shift, f[i].shift);
    }
  }
}

TEST(TemplateStore, TiesGoToTheLowestIdThenOffset) {
  ShiftedSad c{2, 1, false, 1.0};
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    TemplateStore store(1, 8, c, path);
    DenseDescriptor flat{1, 8, std::vector<double>(8, 0.5)};
    store.add({1, 8, std::vector<double>(8, 0.0)});
    store.add(flat);
    store.add(flat);
    auto q = store.prepare(flat);
    auto best = store.best(q, 3, 2);
    ASSERT_EQ(best.size(), 2u);
    EXPECT_EQ(best[0].id, 1u);
    EXPECT_EQ(best[1].id, 2u);
    EXPECT_EQ(best[0].shift, -2);  // every offset ties: the lowest
    auto gated = store.bestGated(q, 1.0);
    ASSERT_TRUE(gated);
    EXPECT_EQ(gated->id, 1u);
  }
}

TEST(TemplateStore, MeanGateSkipsTemplatesOfADifferentMean) {
  ShiftedSad c{0, 1, false, 1.0};
  TemplateStore store(1, 4, c, StorePath::kExact);
  store.add({1, 4, {0.2, 0.2, 0.2, 0.2}});  // mean 0.2: differs by 0.3
  store.add({1, 4, {0.9, 0.1, 0.9, 0.1}});  // mean 0.5: passes, error 0.4
  auto q = store.prepare({1, 4, {0.5, 0.5, 0.5, 0.5}});
  auto m = store.bestGated(q, 0.1);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->id, 1u);
  EXPECT_NEAR(m->error, 0.4, 1e-12);
  // Retrieval ranks every entry, gate or not.
  EXPECT_EQ(store.best(q, 2, 1)[0].id, 0u);
  // Gate edge: |0.5 - 0.2| = 0.3 passes at threshold 0.295 (slack 0.005).
  EXPECT_EQ(store.bestGated(q, 0.2951)->id, 0u);
  TemplateStore empty(1, 4, c, StorePath::kExact);
  EXPECT_FALSE(empty.bestGated(q, 0.1));
}

TEST(TemplateStore, PanoramicShiftIsARotation) {
  ShiftedSad c{0, 1, true, 1.0};
  std::mt19937 rng(3);
  DenseDescriptor d = randomDescriptor(2, 12, rng);
  DenseDescriptor rotated = d;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 12; ++x) rotated.values[y * 12 + x] = d.values[y * 12 + (x + 3) % 12];
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    TemplateStore store(2, 12, c, path);
    store.add(d);
    Match m = store.compare(store.prepare(rotated), 0);
    EXPECT_EQ(m.shift, 3);  // stored column = query column + 3 (mod 12)
    EXPECT_NEAR(m.error, 0.0, 1e-12);
    EXPECT_NEAR(store.shiftToRadians(m.shift), 3.0 / 12 * 2 * std::numbers::pi, 1e-12);
    EXPECT_NEAR(store.shiftToRadians(9), -3.0 / 12 * 2 * std::numbers::pi, 1e-12);
  }
}

TEST(TemplateStore, RejectsAMismatchedDescriptor) {
  TemplateStore store(2, 10, ShiftedSad{1, 1, false, 1.0}, StorePath::kFast);
  EXPECT_THROW(store.add({2, 9, std::vector<double>(18, 0.0)}), std::exception);
  EXPECT_THROW(TemplateStore(1, 4, ShiftedSad{2, 1, false, 1.0}, StorePath::kExact), std::exception);
}

}  // namespace
}  // namespace ratvision::matching
