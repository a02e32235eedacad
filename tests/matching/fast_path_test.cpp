// The fast path gives the exact path's answers, bit for bit: the k best
// (ids, errors, shifts), the learning decision, and the local view cells'
// events, with every SIMD kernel this CPU runs, on random stores built to
// hold ties, values at the 8-bit rounding boundary, values outside the
// quantisation range and errors exactly at the threshold. And it is a
// filter: its bounds hold the exact error, and it re-scores few templates.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "matching/local_view.h"
#include "matching/template_store.h"
#include "tests/matching/comparisons.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;
using descriptors::ShiftedSad;

struct Config {
  std::string name;
  int rows, cols;
  ShiftedSad c;
};

using testing::sad;

std::vector<Config> configs() {
  ShiftedSad full = sad(3, 1, false);
  full.full_overlap = true;
  ShiftedSad full_step = sad(4, 3, false);
  full_step.full_overlap = true;
  ShiftedSad total = sad(0, 1, false);
  total.total = true;
  total.mean_gate = false;
  return {{"central 10x60 s5", 10, 60, sad(5, 1, false)},
          {"central 3x13 s2 step 2", 3, 13, sad(2, 2, false)},
          {"central 1x70 s0", 1, 70, sad(0, 1, false)},
          {"central 4x10 s4 (2s < X)", 4, 10, sad(4, 1, false)},
          {"panoramic 4x8", 4, 8, sad(0, 1, true)},
          {"panoramic 10x12 step 5", 10, 12, sad(0, 5, true)},
          {"full overlap 1x60 s3", 1, 60, full},
          {"full overlap 2x20 s4 step 3", 2, 20, full_step},
          {"total 5x7", 5, 7, total},
          {"value_max 0.25", 2, 30, sad(2, 1, false, 0.25)}};
}

// Cells of one template: smooth random values, some exactly between two
// 8-bit steps ((k + 0.5) / 255), some outside [0, value_max].
DenseDescriptor randomTemplate(const Config& k, std::mt19937& rng, double brightness) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DenseDescriptor d{k.rows, k.cols, {}};
  for (int i = 0; i < k.rows * k.cols; ++i) {
    double v = std::clamp(brightness + 0.3 * (u(rng) - 0.5), 0.0, 1.0);
    const double r = u(rng);
    if (r < 0.1) v = (std::floor(v * 255) + 0.5) / 255;  // at the rounding boundary
    if (r > 0.98) v = 1.0 + u(rng);                      // saturates
    if (r > 0.99) v = -u(rng);
    d.values.push_back(v * k.c.value_max);
  }
  return d;
}

// A store of n templates in clusters of near-copies, exact duplicates among
// them (ties), so that rankings are close as in a real store.
std::vector<DenseDescriptor> storeContents(const Config& k, size_t n, std::mt19937& rng) {
  std::vector<DenseDescriptor> out;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (out.size() < n) {
    const DenseDescriptor base = randomTemplate(k, rng, 0.3 + 0.4 * u(rng));
    for (int copy = 0; copy < 6 && out.size() < n; ++copy) {
      DenseDescriptor d = base;
      if (copy % 3 != 0) {  // copies 0 and 3 are duplicates of the base
        for (double& v : d.values) v += 0.01 * (u(rng) - 0.5) * k.c.value_max;
      }
      out.push_back(d);
    }
  }
  return out;
}

void expectSame(const Match& fast, const Match& exact, const std::string& where) {
  EXPECT_EQ(fast.id, exact.id) << where;
  EXPECT_EQ(fast.error, exact.error) << where;  // bit-equal
  EXPECT_EQ(fast.shift, exact.shift) << where;
}

TEST(FastPath, TopKEqualsTheExactPathWithEveryKernel) {
  for (const Config& k : configs()) {
    std::mt19937 rng(41);
    const auto contents = storeContents(k, 300, rng);
    TemplateStore exact(k.rows, k.cols, k.c, StorePath::kExact);
    for (const auto& d : contents) exact.add(d);
    for (SadKernel kernel : supportedSadKernels()) {
      TemplateStore fast(k.rows, k.cols, k.c, StorePath::kFast, kernel);
      for (const auto& d : contents) fast.add(d);
      for (int trial = 0; trial < 12; ++trial) {
        // Queries: stored templates (error 0 and ties with the duplicates),
        // perturbed copies, and fresh ones.
        DenseDescriptor q = trial < 8 ? contents[(trial * 37) % contents.size()] : randomTemplate(k, rng, 0.5);
        if (trial >= 4 && trial < 8)
          for (double& v : q.values) v += 0.02 * (std::uniform_real_distribution<double>(0, 1)(rng) - 0.5);
        const auto qe = exact.prepare(q);
        const auto qf = fast.prepare(q);
        for (uint32_t end : {1u, 7u, 150u, 300u}) {
          for (size_t top : {size_t{1}, size_t{3}, size_t{10}, size_t{400}}) {
            const auto want = exact.best(qe, end, top);
            const auto got = fast.best(qf, end, top);
            const std::string where = k.name + " " + toString(kernel) + " trial " + std::to_string(trial) +
                                      " end " + std::to_string(end) + " k " + std::to_string(top);
            ASSERT_EQ(got.size(), want.size()) << where;
            for (size_t i = 0; i < got.size(); ++i) expectSame(got[i], want[i], where + " rank " + std::to_string(i));
          }
        }
        for (double threshold : {0.0, 0.02, 0.1, 1.0}) {
          const auto want = exact.bestGated(qe, threshold);
          const auto got = fast.bestGated(qf, threshold);
          const std::string where = k.name + " " + toString(kernel) + " gated " + std::to_string(threshold);
          ASSERT_EQ(got.has_value(), want.has_value()) << where;
          if (got) expectSame(*got, *want, where);
        }
      }
    }
  }
}

// The 8-bit sums can rank two templates the wrong way round when their
// cells round far: in byte units the query is 10.45 everywhere (byte 10),
// A is 9 (byte 9, exact error 1.45 per cell), B is 11.55 (byte 12, exact
// error 1.10). A's 8-bit sum (40) is lower than B's (80), but B is nearer.
// A scanned first sets the cutoff at A's upper bound (1.46 per cell); B's
// lower bound (2 - 0.91) lies below it, so B must be re-scored although its
// sum is far above what the query's rounding alone would allow.
TEST(FastPath, ATemplateThatRoundsFarStillWinsWhenItIsNearer) {
  const ShiftedSad c = sad(0, 1, false);
  const auto cells = [](double byte) { return DenseDescriptor{1, 40, std::vector<double>(40, byte / 255)}; };
  for (SadKernel kernel : supportedSadKernels()) {
    TemplateStore fast(1, 40, c, StorePath::kFast, kernel);
    fast.add(cells(9.0));
    fast.add(cells(11.55));
    const PreparedQuery q = fast.prepare(cells(10.45));
    const auto top = fast.best(q, 2, 1);
    ASSERT_EQ(top.size(), 1u);
    EXPECT_EQ(top[0].id, 1u) << toString(kernel);
    const auto gated = fast.bestGated(q, 0.1);
    ASSERT_TRUE(gated.has_value());
    EXPECT_EQ(gated->id, 1u) << toString(kernel);
  }
}

TEST(FastPath, StoresLargerThanOneScanChunkEqualTheExactPath) {
  // The scan takes 4,096 templates per kernel call: with 5,000 the best can
  // lie in the second call, and the cutoff found in the first carries over.
  const Config k{"central 2x24 s3", 2, 24, sad(3, 1, false)};
  std::mt19937 rng(12);
  const auto contents = storeContents(k, 5000, rng);
  TemplateStore exact(k.rows, k.cols, k.c, StorePath::kExact);
  for (const auto& d : contents) exact.add(d);
  for (SadKernel kernel : supportedSadKernels()) {
    TemplateStore fast(k.rows, k.cols, k.c, StorePath::kFast, kernel);
    for (const auto& d : contents) fast.add(d);
    for (size_t qi : {size_t{10}, size_t{4095}, size_t{4096}, size_t{4700}}) {
      DenseDescriptor q = contents[qi];
      for (double& v : q.values) v += 0.004 * (std::uniform_real_distribution<double>(0, 1)(rng) - 0.5);
      const auto qe = exact.prepare(q);
      const auto qf = fast.prepare(q);
      for (uint32_t end : {4096u, 4097u, 5000u}) {
        const auto want = exact.best(qe, end, 3);
        const auto got = fast.best(qf, end, 3);
        const std::string where = toString(kernel) + " query " + std::to_string(qi) + " end " + std::to_string(end);
        ASSERT_EQ(got.size(), want.size()) << where;
        for (size_t i = 0; i < got.size(); ++i) expectSame(got[i], want[i], where);
      }
      const auto want = exact.bestGated(qe, 0.1);
      const auto got = fast.bestGated(qf, 0.1);
      ASSERT_EQ(got.has_value(), want.has_value()) << toString(kernel) << " query " << qi;
      if (got) expectSame(*got, *want, toString(kernel) + " gated query " + std::to_string(qi));
    }
  }
}

TEST(FastPath, BoundsHoldTheExactErrorOfEveryTemplate) {
  for (const Config& k : configs()) {
    std::mt19937 rng(5);
    const auto contents = storeContents(k, 120, rng);
    for (SadKernel kernel : supportedSadKernels()) {
      TemplateStore fast(k.rows, k.cols, k.c, StorePath::kFast, kernel);
      for (const auto& d : contents) fast.add(d);
      for (int trial = 0; trial < 5; ++trial) {
        const auto q = fast.prepare(randomTemplate(k, rng, 0.5));
        const auto bounds = fast.errorBounds(q, 120);
        ASSERT_EQ(bounds.size(), 120u);
        for (uint32_t id = 0; id < 120; ++id) {
          const double e = fast.compare(q, id).error;
          EXPECT_LE(bounds[id].lo, e) << k.name << " " << toString(kernel) << " id " << id;
          EXPECT_GE(bounds[id].hi, e) << k.name << " " << toString(kernel) << " id " << id;
          // Within one 8-bit step per cell each way (and the saturation).
          EXPECT_LT(bounds[id].lo, bounds[id].hi);
        }
      }
    }
  }
}

TEST(FastPath, ScanErrorsAreTheSameOnBothPathsAndWithinTheBounds) {
  // The display distances (Store::best's `all`) come from the 8-bit scan on
  // both paths: equal to the bit, and inside the bounds of the exact error.
  for (const Config& k : configs()) {
    std::mt19937 rng(13);
    const auto contents = storeContents(k, 60, rng);
    TemplateStore exact(k.rows, k.cols, k.c, StorePath::kExact), fast(k.rows, k.cols, k.c, StorePath::kFast);
    for (const auto& d : contents) {
      exact.add(d);
      fast.add(d);
    }
    const DenseDescriptor q = randomTemplate(k, rng, 0.5);
    std::vector<Match> all_exact, all_fast;
    exact.best(q, 60, 3, &all_exact);
    fast.best(q, 60, 3, &all_fast);
    ASSERT_EQ(all_exact.size(), 60u) << k.name;
    ASSERT_EQ(all_fast.size(), 60u) << k.name;
    const auto bounds = fast.errorBounds(fast.prepare(q), 60);
    for (uint32_t id = 0; id < 60; ++id) {
      expectSame(all_fast[id], all_exact[id], k.name + " id " + std::to_string(id));
      EXPECT_EQ(all_fast[id].id, id);
      EXPECT_LE(bounds[id].lo, all_fast[id].error) << k.name;
      EXPECT_GE(bounds[id].hi, all_fast[id].error) << k.name;
    }
  }
}

TEST(FastPath, AllOffsetsAtOnceEqualsTheOffsetLoopToTheBit) {
  // compare() scores every offset in one pass (no early stop); best() runs
  // the per-offset loop with its early stop. Same sums, same doubles.
  std::mt19937 rng(29);
  for (int shift : {0, 1, 3, 5, 9}) {
    const Config k{"central", 7, 40, sad(shift, 1, false)};
    TemplateStore store(k.rows, k.cols, k.c, StorePath::kExact);
    for (int i = 0; i < 25; ++i) store.add(randomTemplate(k, rng, 0.5));
    for (int trial = 0; trial < 10; ++trial) {
      const auto q = store.prepare(randomTemplate(k, rng, 0.5));
      const Match b = store.best(q, 25, 1)[0];
      const Match c = store.compare(q, b.id);
      EXPECT_EQ(c.error, b.error) << "shift " << shift;
      EXPECT_EQ(c.shift, b.shift) << "shift " << shift;
    }
  }
}

TEST(FastPath, RescoresOnlyTemplatesTheBoundCannotRuleOut) {
  // 2,000 templates far from the query (mean 0.2 away) and one near copy:
  // the best and its few rivals are re-scored, not the store.
  const Config k{"central", 10, 60, sad(5, 1, false)};
  std::mt19937 rng(3);
  TemplateStore fast(k.rows, k.cols, k.c, StorePath::kFast);
  for (int i = 0; i < 2000; ++i) fast.add(randomTemplate(k, rng, 0.3));
  const DenseDescriptor near = randomTemplate(k, rng, 0.5);
  fast.add(near);
  const auto q = fast.prepare(near);
  ASSERT_EQ(fast.best(q, 2001, 1)[0].id, 2000u);
  const FastPathStats s = fast.stats();
  EXPECT_EQ(s.scanned, 2001u);
  EXPECT_GE(s.rescored, 1u);
  EXPECT_LE(s.rescored, 5u);
  // The near copy first: its bound makes the cutoff tight at once, so the
  // far ones are ruled out by their 8-bit sums alone; they still count as
  // scanned.
  TemplateStore first(k.rows, k.cols, k.c, StorePath::kFast);
  first.add(near);
  std::mt19937 rng2(3);
  for (int i = 0; i < 2000; ++i) first.add(randomTemplate(k, rng2, 0.3));
  ASSERT_EQ(first.best(first.prepare(near), 2001, 1)[0].id, 0u);
  EXPECT_EQ(first.stats().scanned, 2001u);
  EXPECT_EQ(first.stats().rescored, 1u);
  // The exact path scans nothing.
  TemplateStore exact(k.rows, k.cols, k.c, StorePath::kExact);
  exact.add(near);
  exact.best(exact.prepare(near), 1, 1);
  EXPECT_EQ(exact.stats().scanned, 0u);
}

TEST(FastPath, ValuesThatAreNotFiniteGiveTheExactAnswer) {
  const Config k{"central", 2, 12, sad(2, 1, false)};
  std::mt19937 rng(8);
  std::vector<DenseDescriptor> contents = storeContents(k, 20, rng);
  contents[3].values[5] = std::numeric_limits<double>::quiet_NaN();
  contents[7].values[0] = std::numeric_limits<double>::infinity();
  contents[9].values[2] = -std::numeric_limits<double>::infinity();
  TemplateStore exact(k.rows, k.cols, k.c, StorePath::kExact), fast(k.rows, k.cols, k.c, StorePath::kFast);
  for (const auto& d : contents) {
    exact.add(d);
    fast.add(d);
  }
  // A query with a NaN cell has an infinite error against every template:
  // the exact ranking is then by id, which only re-scoring everything finds.
  // (Queries near the last cluster: ids 12-17 are then the 8-bit nearest.)
  DenseDescriptor nan_query = contents[13];
  nan_query.values[4] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<DenseDescriptor> queries = {contents[0], contents[3], contents[7], nan_query};
  for (size_t qi = 0; qi < queries.size(); ++qi) {
    for (size_t top : {size_t{3}, size_t{20}}) {
      const auto want = exact.best(exact.prepare(queries[qi]), 20, top);
      const auto got = fast.best(fast.prepare(queries[qi]), 20, top);
      ASSERT_EQ(got.size(), want.size());
      for (size_t i = 0; i < got.size(); ++i)
        expectSame(got[i], want[i], "query " + std::to_string(qi) + " k " + std::to_string(top));
    }
  }
}

// A sequence whose errors sit exactly at the threshold: cells on the grid
// of 1/64 (binary fractions, so both paths and the threshold are exact),
// threshold 4/64, views that differ from a template by exactly 4/64 per cell
// (a match) or 5/64 (a new template), plus exact repeats (ties).
TEST(FastPath, LocalViewCellsAtTheThresholdAndAtTiesDecideAlike) {
  const double threshold = 4.0 / 64;
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> level(8, 56), pick(0, 9);
  std::vector<DenseDescriptor> views;
  std::vector<DenseDescriptor> places;
  for (int p = 0; p < 10; ++p) {
    DenseDescriptor d{2, 16, {}};
    for (int i = 0; i < 32; ++i) d.values.push_back(level(rng) / 64.0);
    places.push_back(d);
  }
  for (int f = 0; f < 400; ++f) {
    DenseDescriptor v = places[pick(rng)];
    const int delta = f % 4 == 0 ? 0 : (f % 4 == 1 ? 4 : (f % 4 == 2 ? -4 : 5));
    for (double& x : v.values) x += delta / 64.0;
    views.push_back(v);
  }
  for (int window : {0, 2}) {
    for (SadKernel kernel : supportedSadKernels()) {
      ShiftedSad c = sad(2, 1, false, 255.0 / 256.0);
      TemplateStore exact(2, 16, c, StorePath::kExact), fast(2, 16, c, StorePath::kFast, kernel);
      descriptors::LearningRules rules;
      rules.expectation_window = window;
      LocalViewCells ce(exact, threshold, rules), cf(fast, threshold, rules);
      size_t at_threshold = 0;
      for (uint32_t f = 0; f < views.size(); ++f) {
        const LearningEvent a = ce.observe(views[f], f), b = cf.observe(views[f], f);
        const std::string where = toString(kernel) + " window " + std::to_string(window) + " frame " + std::to_string(f);
        ASSERT_EQ(b.template_id, a.template_id) << where;
        ASSERT_EQ(b.is_new, a.is_new) << where;
        ASSERT_EQ(b.error, a.error) << where;
        at_threshold += a.error == threshold ? 1 : 0;
      }
      EXPECT_GT(at_threshold, 20u);  // the threshold was really hit
    }
  }
}

}  // namespace
}  // namespace ratvision::matching
