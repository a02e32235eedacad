// The template store against hand-computed values and a plain loop over the
// formula, on both paths; the mean gate's slack on both sides; ties,
// offsets, quantisation and the panoramic shift.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "common/error.h"
#include "matching/template_store.h"
#include "tests/matching/comparisons.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;
using descriptors::ShiftedSad;

constexpr StorePath kPaths[] = {StorePath::kExact, StorePath::kFast};

// value_max 255/256 makes the fast path's step exactly 1/256 (255 / (255/256)
// = 256), so cells k/256 quantise without loss and every error below is a
// binary fraction both paths compute exactly.
constexpr double kByteMax = 255.0 / 256.0;
constexpr double b256(int k) { return k / 256.0; }

using testing::sad;

DenseDescriptor randomDescriptor(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DenseDescriptor d{rows, cols, {}};
  for (int i = 0; i < rows * cols; ++i) d.values.push_back(u(rng));
  return d;
}

// Cells rounded to the 8-bit grid k/255 (value_max 1): the fast path stores
// them without loss.
DenseDescriptor onGrid(DenseDescriptor d) {
  for (double& v : d.values) v = std::round(v * 255) / 255;
  return d;
}

// The formula written out plainly: mean absolute difference of the query's
// central columns against the stored columns at each offset (every circular
// offset for a panoramic template); strictly lower replaces, so ties keep the
// first offset.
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

TEST(TemplateStore, FullOverlapIsTheLowestMeanOverEachShiftsWholeOverlap) {
  // X = 4, s = 1, in units of 1/256: query (30 20 30 0), stored (20 30 20 30).
  // Full overlap (template column = query column + shift):
  //   shift -1: query cols 1..3 (20 30 0) vs stored 0..2 (20 30 20) -> 20 / 3
  //   shift  0: 10 + 10 + 10 + 30 = 60 over 4 -> 15
  //   shift +1: query cols 0..2 (30 20 30) vs stored 1..3 (30 20 30) -> 0
  // -> shift +1, error 0. The central window (query cols 1..2 = (20 30))
  // matches at offsets 0 and 2 alike: the first, shift -1, error 0.
  // Stored (32 26 24 14): shift -1: 12 + 4 + 24 = 40 (mean 13.3); shift 0:
  // 2 + 6 + 6 + 14 = 28 (mean 7); shift +1: 4 + 4 + 16 = 24 (mean 8). The
  // lowest mean is shift 0, error 7, although shift +1 has the lowest sum.
  ShiftedSad full = sad(1, 1, false, kByteMax);
  full.full_overlap = true;
  for (StorePath path : kPaths) {
    TemplateStore f(1, 4, full, path), c(1, 4, sad(1, 1, false, kByteMax), path);
    for (TemplateStore* st : {&f, &c}) {
      st->add({1, 4, {b256(20), b256(30), b256(20), b256(30)}});
      st->add({1, 4, {b256(32), b256(26), b256(24), b256(14)}});
    }
    const DenseDescriptor q{1, 4, {b256(30), b256(20), b256(30), 0}};
    Match m = f.compare(f.prepare(q), 0);
    EXPECT_EQ(m.shift, 1) << toString(path);
    EXPECT_EQ(m.error, 0.0) << toString(path);
    m = c.compare(c.prepare(q), 0);
    EXPECT_EQ(m.shift, -1) << toString(path);
    EXPECT_EQ(m.error, 0.0) << toString(path);
    m = f.compare(f.prepare(q), 1);
    EXPECT_EQ(m.shift, 0) << toString(path);
    EXPECT_DOUBLE_EQ(m.error, 7.0 / 256) << toString(path);
    // best() ranks by the mean as well.
    const auto top = f.best(f.prepare(q), 2, 2);
    ASSERT_EQ(top.size(), 2u);
    EXPECT_EQ(top[0].id, 0u);
    EXPECT_EQ(top[1].id, 1u);
    EXPECT_DOUBLE_EQ(top[1].error, 7.0 / 256);
  }
  // Full overlap has no meaning for panoramic templates or total errors.
  ShiftedSad bad = full;
  bad.panoramic = true;
  EXPECT_THROW(TemplateStore(1, 4, bad, StorePath::kExact), Error);
  bad = full;
  bad.total = true;
  EXPECT_THROW(TemplateStore(1, 4, bad, StorePath::kFast), Error);
}

TEST(TemplateStore, FullOverlapAgreesWithAPlainLoopOnBothPaths) {
  // Mean over X - |shift| columns per shift, strictly lower replaces.
  std::mt19937 rng(17);
  for (auto [shift, step] : {std::pair{3, 1}, std::pair{4, 3}, std::pair{0, 1}}) {
    ShiftedSad c = sad(shift, step, false);
    c.full_overlap = true;
    const int X = 12, Y = 3;
    for (StorePath path : kPaths) {
      TemplateStore store(Y, X, c, path);
      std::vector<DenseDescriptor> stored;
      for (int i = 0; i < 20; ++i) {
        stored.push_back(randomDescriptor(Y, X, rng));
        store.add(stored.back());
      }
      const DenseDescriptor q = randomDescriptor(Y, X, rng);
      for (int i = 0; i < 20; ++i) {
        Match want{0, std::numeric_limits<double>::infinity(), 0};
        for (int o = 0; o <= 2 * shift; o += step) {
          const int sh = o - shift;
          double sum = 0;
          int n = 0;
          for (int y = 0; y < Y; ++y)
            for (int x = 0; x < X; ++x) {
              if (x + sh < 0 || x + sh >= X) continue;
              sum += std::abs(q.values[y * X + x] - stored[i].values[y * X + x + sh]);
              ++n;
            }
          if (sum / n < want.error) want = {0, sum / n, sh};
        }
        const Match got = store.compare(store.prepare(q), static_cast<uint32_t>(i));
        EXPECT_NEAR(got.error, want.error, 1e-12) << toString(path) << " template " << i;
        EXPECT_EQ(got.shift, want.shift) << toString(path) << " template " << i;
      }
    }
  }
}

TEST(TemplateStore, HandComputedTwoRowsBestAtTheLastOffsetOnBothPaths) {
  // 2 x 5 cells, shift 1: offsets 0, 1, 2 compare 2 x 3 = 6 cells. In units
  // of 1/256, stored rows (10 20 30 40 90) and (0 0 0 0 0); query central
  // columns (30 40 90) and (0 0 6), outer columns 200 (never compared).
  //   offset 0: |30-10|+|40-20|+|90-30| + 6 = 106
  //   offset 1: |30-20|+|40-30|+|90-40| + 6 = 76
  //   offset 2: 0 + 0 + 0 + 6 = 6   -> best, shift +1, error 6 / 6 = 1/256.
  for (StorePath path : kPaths) {
    TemplateStore store(2, 5, sad(1, 1, false, kByteMax), path);
    EXPECT_EQ(store.comparedCells(), 6);
    store.add({2, 5, {b256(10), b256(20), b256(30), b256(40), b256(90), 0, 0, 0, 0, 0}});
    const auto q = store.prepare(
        {2, 5, {b256(200), b256(30), b256(40), b256(90), b256(200), b256(200), 0, 0, b256(6), b256(200)}});
    const Match m = store.compare(q, 0);
    EXPECT_EQ(m.shift, 1) << toString(path);
    EXPECT_DOUBLE_EQ(m.error, 1.0 / 256) << toString(path);
  }
}

TEST(TemplateStore, StepSkipsOffsetsAndReachesTheLastOnBothPaths) {
  // 1 x 6 cells, shift 2, step 2: offsets 0, 2, 4 (shifts -2, 0, +2) over
  // the 2 central columns. Stored (0 0 0 0 50 60): the query's central
  // (50 60) equals the stored columns at offset 4 only -> shift +2, error 0.
  // A query equal at the odd offset 3, stored cols 3..4 = (0 50): that
  // offset is skipped; offset 2 gives |0-0| + |50-0| = 50, offset 4 gives
  // |0-50| + |50-60| = 60, offset 0 gives 50 -> first of the ties, shift -2,
  // error 50 / 2 = 25/256.
  for (StorePath path : kPaths) {
    TemplateStore store(1, 6, sad(2, 2, false, kByteMax), path);
    EXPECT_EQ(store.comparedCells(), 2);
    store.add({1, 6, {0, 0, 0, 0, b256(50), b256(60)}});
    Match m = store.compare(store.prepare({1, 6, {b256(9), b256(9), b256(50), b256(60), b256(9), b256(9)}}), 0);
    EXPECT_EQ(m.shift, 2) << toString(path);
    EXPECT_EQ(m.error, 0.0) << toString(path);
    m = store.compare(store.prepare({1, 6, {b256(9), b256(9), 0, b256(50), b256(9), b256(9)}}), 0);
    EXPECT_EQ(m.shift, -2) << toString(path);
    EXPECT_DOUBLE_EQ(m.error, 25.0 / 256) << toString(path);
  }
}

TEST(TemplateStore, ExactPathAgreesWithThePlainFormula) {
  std::mt19937 rng(5);
  for (ShiftedSad c : {sad(5, 1, false), sad(4, 2, false), sad(0, 1, true), sad(0, 3, true)}) {
    TemplateStore store(10, 60, c, StorePath::kExact);
    std::vector<DenseDescriptor> stored;
    for (int i = 0; i < 20; ++i) {
      stored.push_back(randomDescriptor(10, 60, rng));
      store.add(stored.back());
    }
    DenseDescriptor q = randomDescriptor(10, 60, rng);
    auto pq = store.prepare(q);
    auto all = store.compareAll(pq, 20);
    ASSERT_EQ(all.size(), 20u);
    for (int i = 0; i < 20; ++i) {
      Match r = reference(q, stored[i], c);
      EXPECT_EQ(all[i].id, static_cast<uint32_t>(i));
      EXPECT_NEAR(all[i].error, r.error, 1e-12);
      EXPECT_EQ(all[i].shift, r.shift);
    }
  }
}

TEST(TemplateStore, FastPathScanIsThePlainFormulaOnGridValues) {
  // Cells on the 8-bit grid quantise without loss, so every kernel's bounds
  // are centred on the exact error, 2 x 0.01 steps wide (the slack). Sizes
  // chosen for the SIMD kernels: compared runs of 500 (15 AVX2 chunks + a
  // tail of 20, 7 AVX-512 chunks + 52), 27 (tail only), 32 and 120 bytes;
  // 11, 3, 8 and 4 offsets (the 4-at-a-time loop, its remainder, or both).
  struct Case {
    int rows, cols;
    ShiftedSad c;
  };
  std::mt19937 rng(6);
  for (const Case& k : {Case{10, 60, sad(5, 1, false)}, Case{3, 13, sad(2, 2, false)},
                        Case{4, 8, sad(0, 1, true)}, Case{10, 12, sad(0, 3, true)}}) {
    std::vector<DenseDescriptor> stored;
    for (int i = 0; i < 30; ++i) stored.push_back(onGrid(randomDescriptor(k.rows, k.cols, rng)));
    const DenseDescriptor q = onGrid(randomDescriptor(k.rows, k.cols, rng));
    for (SadKernel kernel : supportedSadKernels()) {
      TemplateStore fast(k.rows, k.cols, k.c, StorePath::kFast, kernel);
      for (const auto& d : stored) fast.add(d);
      const auto bounds = fast.errorBounds(fast.prepare(q), 100);  // stops at the store's end
      ASSERT_EQ(bounds.size(), 30u);
      for (int i = 0; i < 30; ++i) {
        const std::string where = toString(kernel) + " " + std::to_string(k.rows) + "x" +
                                  std::to_string(k.cols) + " template " + std::to_string(i);
        const Match r = reference(q, stored[i], k.c);
        EXPECT_NEAR((bounds[i].lo + bounds[i].hi) / 2, r.error, 1e-12) << where;
        EXPECT_NEAR(bounds[i].hi - bounds[i].lo, 0.02 / 255, 1e-12) << where;
      }
      // compare() refuses ids past the end.
      EXPECT_THROW(fast.compare(fast.prepare(q), 30), std::exception);
      EXPECT_NO_THROW(fast.compare(fast.prepare(q), 29));
    }
  }
}

TEST(TemplateStore, FastPathBoundsFollowTheRoundingToTheNearestStep) {
  // Step 1/256: 1.6 steps round to 2, 1.4 to 1, so template 1 against zeros
  // scans as (2 + 1) / 2 = 1.5 steps per cell with a rounding error of
  // (0.4 + 0.4) / 2 = 0.4 per cell (+ 0.01 slack): bounds 1.5 -+ 0.41 steps.
  // Truncation would scan 1 step with 0.5 per cell: 0.49 .. 1.51 steps.
  TemplateStore store(1, 2, sad(0, 1, false, kByteMax), StorePath::kFast);
  store.add({1, 2, {b256(0), b256(0)}});
  store.add({1, 2, {1.6 / 256, 1.4 / 256}});
  const auto zero = store.prepare({1, 2, {0, 0}});
  const auto b = store.errorBounds(zero, 2);
  EXPECT_NEAR(b[1].lo, 1.09 / 256, 1e-12);
  EXPECT_NEAR(b[1].hi, 1.91 / 256, 1e-12);
  EXPECT_DOUBLE_EQ(store.compare(zero, 1).error, 1.5 / 256);  // the exact error
  // The query is rounded too: (1.6, 1.4) scans as (2, 1) against (0, 0).
  const auto q = store.prepare({1, 2, {1.6 / 256, 1.4 / 256}});
  EXPECT_NEAR(store.errorBounds(q, 1)[0].lo, 1.09 / 256, 1e-12);
  // Cells outside [0, value_max] saturate at 0 and 255; the bound widens by
  // what the saturation cut off (0.5 * 255 = 127.5 steps each) and still
  // holds the exact error, 0.5.
  TemplateStore sat(1, 2, sad(0, 1, false, 1.0), StorePath::kFast);
  sat.add({1, 2, {1.5, -0.5}});
  const auto s = sat.errorBounds(sat.prepare({1, 2, {1.0, 0.0}}), 1)[0];
  EXPECT_NEAR(s.lo, (0.0 - 127.51) / 255, 1e-12);
  EXPECT_NEAR(s.hi, (0.0 + 127.51) / 255, 1e-12);
  EXPECT_EQ(sat.compare(sat.prepare({1, 2, {1.0, 0.0}}), 0).error, 0.5);
}

TEST(TemplateStore, FastPathErrorIsInTheUnitsOfTheCells) {
  // value_max 2: byte 255 means 2.0, so the cell pair (2.0, 0.0) against
  // (0.0, 0.0) is 255 steps of 2/255 over 2 cells -> error 1.0; with
  // `total`, the sum 2.0.
  for (bool total : {false, true}) {
    ShiftedSad c = sad(0, 1, false, 2.0);
    c.total = total;
    TemplateStore store(1, 2, c, StorePath::kFast);
    store.add({1, 2, {2.0, 0.0}});
    EXPECT_DOUBLE_EQ(store.compare(store.prepare({1, 2, {0.0, 0.0}}), 0).error, total ? 2.0 : 1.0);
  }
}

TEST(TemplateStore, TiesGoToTheLowestIdThenOffset) {
  ShiftedSad c{2, 1, false, 1.0};
  for (StorePath path : kPaths) {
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
    EXPECT_EQ(gated->shift, -2);
  }
}

// A 1 x 8 template around the query's value 0.5: mean 0.5 + mean_offset,
// cells alternating +-swing about it.
DenseDescriptor around(double mean_offset, double swing) {
  DenseDescriptor d{1, 8, {}};
  for (int i = 0; i < 8; ++i) d.values.push_back(0.5 + mean_offset + (i % 2 ? -swing : swing));
  return d;
}

TEST(TemplateStore, MeanGateSlackOnBothSidesOnBothPaths) {
  // Threshold 0.125: the gate passes templates whose mean differs from the
  // query's (0.5) by at most 0.125 + 0.005 = 0.13. Means come from the
  // unquantised cells (prepare/add), so 8-bit rounding cannot move them; a
  // margin of 0.001 is far above double rounding (~1e-16).
  //   id 0, A: mean off by 0.129 (inside), cells 0.129 +- 0.3:
  //            error (0.429 + 0.171) / 2 = 0.3
  //   id 1, B: mean off by 0.131 (outside), uniform: error 0.131, the lowest
  //   id 2, D: same mean, cells +- 0.45: error 0.45
  // With the gate: A (B is gated out, A beats D). Without it: B. Were the
  // slack 0.05, B would pass; were it 0, A would be gated out too (-> D).
  const double threshold = 0.125;
  for (StorePath path : kPaths) {
    for (double sign : {1.0, -1.0}) {  // template means above and below the query's
      for (bool gate : {true, false}) {
        ShiftedSad c = sad(0, 1, false);
        c.mean_gate = gate;
        TemplateStore store(1, 8, c, path);
        store.add(around(sign * 0.129, 0.3));
        store.add(around(sign * 0.131, 0.0));
        store.add(around(0.0, 0.45));
        const auto q = store.prepare(around(0.0, 0.0));
        const auto m = store.bestGated(q, threshold);
        const std::string where = toString(path) + (sign > 0 ? " above" : " below") + (gate ? " gated" : "");
        ASSERT_TRUE(m) << where;
        EXPECT_EQ(m->id, gate ? 0u : 1u) << where;
        EXPECT_NEAR(m->error, gate ? 0.3 : 0.131, 1e-12) << where;
        // Retrieval ranks every entry, gate or not.
        EXPECT_EQ(store.best(q, 3, 1)[0].id, 1u) << where;
      }
    }
  }
}

TEST(TemplateStore, MeanGateCanLeaveNothingOnBothPaths) {
  for (StorePath path : kPaths) {
    TemplateStore store(1, 8, sad(0, 1, false), path);
    const auto q = store.prepare(around(0.0, 0.0));
    EXPECT_FALSE(store.bestGated(q, 0.1)) << "empty, " << toString(path);
    store.add(around(0.2, 0.0));   // off by 0.2 > 0.105
    store.add(around(-0.2, 0.0));  // off by 0.2 > 0.105
    EXPECT_FALSE(store.bestGated(q, 0.1)) << toString(path);
    ASSERT_TRUE(store.bestGated(q, 0.2)) << toString(path);  // 0.2 <= 0.205
  }
}

// OpenRatSLAM's learning search written out: the lowest error among the
// templates that pass the mean gate, ties to the lowest id.
std::optional<Match> referenceGated(const std::vector<DenseDescriptor>& stored, const DenseDescriptor& q,
                                    const ShiftedSad& c, double threshold) {
  auto mean = [](const DenseDescriptor& d) {
    double s = 0;
    for (double v : d.values) s += v;
    return s / static_cast<double>(d.values.size());
  };
  std::optional<Match> best;
  for (size_t id = 0; id < stored.size(); ++id) {
    if (std::abs(mean(q) - mean(stored[id])) > threshold + 0.005) continue;
    Match m = reference(q, stored[id], c);
    m.id = static_cast<uint32_t>(id);
    if (!best || m.error < best->error) best = m;
  }
  return best;
}

TEST(TemplateStore, BestGatedIsThePlainGatedMinimumOnBothPaths) {
  // Templates of random brightness (means spread over 0.3..0.7) so that the
  // gate takes some and leaves others; the best is rarely the last id.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> brightness(-0.2, 0.2);
  for (ShiftedSad c : {sad(3, 1, false), sad(0, 2, true)}) {
    std::vector<DenseDescriptor> stored;
    for (int i = 0; i < 40; ++i) {
      DenseDescriptor d = randomDescriptor(4, 20, rng);
      const double offset = brightness(rng);
      for (double& v : d.values) v = std::clamp(0.5 + offset + 0.3 * (v - 0.5), 0.0, 1.0);
      stored.push_back(onGrid(d));
    }
    for (StorePath path : kPaths) {
      TemplateStore store(4, 20, c, path);
      for (const auto& d : stored) store.add(d);
      size_t gated_out = 0;
      for (int trial = 0; trial < 10; ++trial) {
        // A revisit of a stored template, brighter or darker by 0.04 and
        // noisy: the gate of threshold 0.02 (0.025) leaves its source out,
        // that of 0.1 (0.105) lets it in.
        const DenseDescriptor q = stored[static_cast<size_t>(rng() % 40)];
        const double bright = trial % 2 ? 0.04 : -0.04;
        DenseDescriptor noisy = q;
        for (double& v : noisy.values)
          v = std::clamp(v + bright + 0.05 * (static_cast<double>(rng() % 3) - 1.0), 0.0, 1.0);
        noisy = onGrid(noisy);
        for (double threshold : {0.02, 0.1}) {
          const auto want = referenceGated(stored, noisy, c, threshold);
          const auto got = store.bestGated(store.prepare(noisy), threshold);
          ASSERT_EQ(got.has_value(), want.has_value());
          if (!want) continue;
          EXPECT_EQ(got->id, want->id) << toString(path) << " trial " << trial;
          EXPECT_EQ(got->shift, want->shift) << toString(path) << " trial " << trial;
          EXPECT_NEAR(got->error, want->error, 1e-9) << toString(path);
          gated_out += store.best(store.prepare(noisy), 40, 1)[0].id != want->id;
        }
      }
      EXPECT_GT(gated_out, 0u) << "the gate never changed the answer; the test proves nothing";
    }
  }
}

TEST(TemplateStore, PanoramicShiftIsARotation) {
  ShiftedSad c{0, 1, true, 1.0};
  std::mt19937 rng(3);
  DenseDescriptor d = randomDescriptor(2, 12, rng);
  for (StorePath path : kPaths) {
    for (int rot : {3, 11}) {  // 11: the last offset
      DenseDescriptor rotated = d;
      for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 12; ++x) rotated.values[y * 12 + x] = d.values[y * 12 + (x + rot) % 12];
      TemplateStore store(2, 12, c, path);
      EXPECT_EQ(store.comparedCells(), 24);
      store.add(randomDescriptor(2, 12, rng));  // a neighbour block the doubled layout must not reach
      store.add(d);
      store.add(randomDescriptor(2, 12, rng));
      Match m = store.compare(store.prepare(rotated), 1);
      EXPECT_EQ(m.shift, rot) << toString(path);  // stored column = query column + rot (mod 12)
      EXPECT_NEAR(m.error, 0.0, 1e-12) << toString(path);
    }
  }
}

TEST(TemplateStore, PanoramicStepReachesTheLastOffset) {
  // 12 columns, step 3: offsets 0, 3, 6, 9. A rotation by 9 is found exactly.
  std::mt19937 rng(8);
  const DenseDescriptor d = onGrid(randomDescriptor(3, 12, rng));
  DenseDescriptor rotated = d;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 12; ++x) rotated.values[y * 12 + x] = d.values[y * 12 + (x + 9) % 12];
  for (StorePath path : kPaths) {
    TemplateStore store(3, 12, sad(0, 3, true), path);
    store.add(d);
    const Match m = store.compare(store.prepare(rotated), 0);
    EXPECT_EQ(m.shift, 9) << toString(path);
    EXPECT_EQ(m.error, 0.0) << toString(path);
  }
}

TEST(TemplateStore, ShiftToRadiansWrapsAbovePi) {
  // 12 columns: shift s is s/12 of a turn; half a turn (6) stays +pi (the
  // range is (-pi, pi]), 7 wraps to -5/12 of a turn. 6/12*2 = 1 exactly, so
  // r == pi to the bit.
  TemplateStore pano(1, 12, sad(0, 1, true), StorePath::kExact);
  EXPECT_DOUBLE_EQ(pano.shiftToRadians(0), 0.0);
  EXPECT_DOUBLE_EQ(pano.shiftToRadians(3), std::numbers::pi / 2);
  EXPECT_EQ(pano.shiftToRadians(6), std::numbers::pi);
  EXPECT_DOUBLE_EQ(pano.shiftToRadians(7), -5.0 / 6 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(pano.shiftToRadians(9), -std::numbers::pi / 2);
  // A non-panoramic shift is a translation, no rotation.
  TemplateStore flat(1, 12, sad(2, 1, false), StorePath::kExact);
  EXPECT_EQ(flat.shiftToRadians(2), 0.0);
}

TEST(TemplateStore, RejectsAMismatchedDescriptorAndNoComparedColumns) {
  TemplateStore store(2, 10, ShiftedSad{1, 1, false, 1.0}, StorePath::kFast);
  EXPECT_THROW(store.add({2, 9, std::vector<double>(18, 0.0)}), std::exception);
  EXPECT_THROW(store.prepare({1, 10, std::vector<double>(10, 0.0)}), std::exception);
  // cols - 2 * shift: 0 columns is refused, 1 column is a valid store.
  EXPECT_THROW(TemplateStore(1, 4, ShiftedSad{2, 1, false, 1.0}, StorePath::kExact), std::exception);
  EXPECT_NO_THROW(TemplateStore(1, 5, ShiftedSad{2, 1, false, 1.0}, StorePath::kExact));
  EXPECT_EQ(TemplateStore(3, 5, ShiftedSad{2, 1, false, 1.0}, StorePath::kExact).comparedCells(), 3);
  EXPECT_THROW(TemplateStore(1, 4, ShiftedSad{0, 0, false, 1.0}, StorePath::kExact), std::exception);
  EXPECT_THROW(TemplateStore(0, 4, ShiftedSad{0, 1, false, 1.0}, StorePath::kExact), std::exception);
}

}  // namespace
}  // namespace ratvision::matching
