// Sequence matching (matching/sequence.h): a hand-computed case, options
// and their errors, the online rule, and agreement with a plain reference
// written here from OpenSeqSLAM's and OpenSeqSLAM2.0's rules (whole
// matrices, explicit bounds, the shift applied to every cell).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "matching/sequence.h"
#include "tests/matching/plain_sequence.h"

namespace {

using ratvision::matching::SequenceMatch;
using ratvision::matching::SequenceMatcher;
using ratvision::matching::SequenceOptions;
using ratvision::matching::SequencePosing;

using ratvision::matching::testing::Columns;
using ratvision::matching::testing::PlainResult;
using ratvision::matching::testing::plainSequence;

std::vector<SequenceMatch> runMatcher(const SequenceOptions& o, const SequencePosing& p, const Columns& d,
                                      size_t k) {
  SequenceMatcher m(o, p, k);
  for (const auto& c : d) m.addColumn(c);
  return m.finish();
}

// ---- Data -----------------------------------------------------------------

// Two traversals: uniform noise with a low path of varying speed.
Columns twoTraversals(size_t refs, size_t queries, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Columns d(queries, std::vector<double>(refs));
  for (size_t j = 0; j < queries; ++j) {
    const double path = 3.0 + 1.1 * static_cast<double>(j) + 2.0 * std::sin(static_cast<double>(j) / 7.0);
    for (size_t i = 0; i < refs; ++i) d[j][i] = u(rng) + (std::abs(static_cast<double>(i) - path) < 1.0 ? -0.6 : 0.0);
  }
  std::fill(d[20].begin(), d[20].end(), 0.7);  // a blank query: no best reference, no contrast
  return d;
}

// One sequence: frames [half, 2 half) revisit [0, half) at speed 1.
Columns oneSequence(size_t frames, size_t min_gap, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Columns d(frames);
  const size_t half = frames / 2;
  for (size_t j = 0; j < frames; ++j) {
    d[j].resize(j > min_gap ? j - min_gap : 0);
    for (size_t i = 0; i < d[j].size(); ++i)
      d[j][i] = u(rng) + (j >= half && i + half == j ? -0.7 : 0.0);
  }
  std::fill(d[frames - 12].begin(), d[frames - 12].end(), 0.7);  // a blank query
  return d;
}

SequenceOptions withMethod(const std::string& method) {
  SequenceOptions o;
  o.method = method;
  if (method != "openseqslam") o.ds = 15;  // OpenSeqSLAM2.0's default
  return o;
}

void expectAgreement(const SequenceOptions& o, const SequencePosing& p, const Columns& d, const std::string& what) {
  const size_t k = 25;
  const std::vector<SequenceMatch> got = runMatcher(o, p, d, k);
  const PlainResult want = plainSequence(o, p, d, k);
  ASSERT_EQ(got.size(), d.size());
  size_t searched = 0;
  for (size_t q = 0; q < d.size(); ++q) {
    const auto& g = got[q].matches.best;
    ASSERT_EQ(g.size(), want.ranked[q].size()) << what << ", query " << q;
    EXPECT_EQ(got[q].matches.ref_end, p.rowsOf(q)) << what << ", query " << q;
    searched += !g.empty();
    for (size_t i = 0; i < g.size(); ++i) {
      EXPECT_EQ(g[i].id, want.ranked[q][i].first) << what << ", query " << q << ", rank " << i;
      EXPECT_NEAR(g[i].error, want.ranked[q][i].second, 1e-9) << what << ", query " << q << ", rank " << i;
    }
    EXPECT_EQ(got[q].trajectory, want.trajectory[q]) << what << ", query " << q;
  }
  EXPECT_GT(searched, d.size() / 2) << what;
}

// ---- Tests ----------------------------------------------------------------

// D(i, j) = 1 + |i - (j + 1)|, no enhancement, ds 2 at velocity 1: query 1
// sums columns 0..2 along start s = r - 1, so S(r) = 3 (1 + |r - 2|) for
// r in 1..4 (r = 0 starts before the data, r = 5 runs past it: inf). The
// best is r = 2 (S 3); +-1 around it is excluded, so the rival is r = 4
// (S 9); the shift is 3 x min = 3: errors 0 for r = 2, (6 - 3) / 6 = 0.5
// for r = 1 and 3, 1 for r = 4. Queries 0 and 3 have no sequence around them.
TEST(Sequence, HandComputedOpenSeqSlamCase) {
  SequenceOptions o;
  o.ds = 2;
  o.vmin = o.vmax = 1.0;
  o.contrast_window = 0;
  o.uniqueness_window = 2;
  const SequencePosing p{6, 4, false, 0};
  Columns d(4, std::vector<double>(6));
  for (size_t j = 0; j < 4; ++j)
    for (size_t i = 0; i < 6; ++i) d[j][i] = 1.0 + std::abs(static_cast<double>(i) - static_cast<double>(j + 1));
  const auto got = runMatcher(o, p, d, 10);
  EXPECT_TRUE(got[0].matches.best.empty());
  EXPECT_TRUE(got[3].matches.best.empty());
  const auto& b = got[1].matches.best;
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0].id, 2u);
  EXPECT_DOUBLE_EQ(b[0].error, 0.0);
  EXPECT_EQ(b[1].id, 1u);
  EXPECT_DOUBLE_EQ(b[1].error, 0.5);
  EXPECT_EQ(b[2].id, 3u);
  EXPECT_DOUBLE_EQ(b[2].error, 0.5);
  EXPECT_EQ(b[3].id, 4u);
  EXPECT_DOUBLE_EQ(b[3].error, 1.0);
  EXPECT_EQ(got[1].first_column, 0u);
  EXPECT_EQ(got[1].trajectory, (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(got[2].matches.best[0].id, 3u);
  // Velocity 1.5 (move 3 of ds 2): rows start + floor(1.5 k) = s, s + 1,
  // s + 3. With D(i, j) = 1 + |i - p(j)| for the path p = 1, 2, 4, query 1
  // sums 3 (1 + |s - 1|): the best start is 1, the match start + ds/2 = 2,
  // the trajectory 1, 2, 4.
  o.vmin = o.vmax = 1.5;
  const int path[4] = {1, 2, 4, 5};
  for (size_t j = 0; j < 4; ++j)
    for (size_t i = 0; i < 6; ++i) d[j][i] = 1.0 + std::abs(static_cast<double>(i) - path[j]);
  const auto fast = runMatcher(o, p, d, 10);
  ASSERT_FALSE(fast[1].matches.best.empty());
  EXPECT_EQ(fast[1].matches.best[0].id, 2u);
  EXPECT_EQ(fast[1].trajectory, (std::vector<int64_t>{1, 2, 4}));
}

// A window of equal cells has no contrast, whatever its mean rounds to
// (eleven 0.7s do not average to 0.7 in doubles); elsewhere a cell is its
// distance from its window's mean in standard deviations.
TEST(Sequence, FlatWindowsEnhanceToZero) {
  std::vector<double> d(40, 0.7);
  for (double x : ratvision::matching::enhancedColumn(d, 10)) EXPECT_EQ(x, 0.0);
  for (size_t i = 0; i < 10; ++i) d[i] = 0.1 * static_cast<double>(i % 3);  // contrast only near the start
  const std::vector<double> e = ratvision::matching::enhancedColumn(d, 10);
  for (size_t i = 15; i < 40; ++i) EXPECT_EQ(e[i], 0.0) << i;  // windows within the flat run
  // Cell 0's window is cells 0..5: 0, 0.1, 0.2, 0, 0.1, 0.2 (mean 0.1, sd sqrt(0.04 / 5)).
  EXPECT_NEAR(e[0], -0.1 / std::sqrt(0.04 / 5), 1e-12);
  EXPECT_EQ(ratvision::matching::enhancedColumn(d, 0), d);
}

// OpenSeqSLAM's defaults give moves 8..12 of ds 10; OpenSeqSLAM2.0's ds 15
// has the distinct velocities 6/7, 1, 8/7 of its first column's offsets
// -6, -7, -8, and v_step 0.1 snaps onto all three.
TEST(Sequence, TrajectoriesOfTheReferencesDefaults) {
  const auto one = ratvision::matching::sequenceShape(SequenceOptions{}, false);
  ASSERT_EQ(one.trajectories.size(), 5u);
  EXPECT_EQ(one.columns.front(), -5);
  EXPECT_EQ(one.columns.back(), 5);
  EXPECT_EQ(one.trajectories[0].rows, (std::vector<int>{-5, -5, -4, -3, -2, -1, -1, 0, 1, 2, 3}));  // floor(0.8 k) - 5
  EXPECT_EQ(one.trajectories[4].rows, (std::vector<int>{-5, -4, -3, -2, -1, 1, 2, 3, 4, 5, 7}));   // floor(1.2 k) - 5
  const auto two = ratvision::matching::sequenceShape(withMethod("traj"), false);
  ASSERT_EQ(two.trajectories.size(), 3u);
  EXPECT_DOUBLE_EQ(two.trajectories[0].v, 6.0 / 7.0);
  EXPECT_DOUBLE_EQ(two.trajectories[1].v, 1.0);
  EXPECT_DOUBLE_EQ(two.trajectories[2].v, 8.0 / 7.0);
  EXPECT_EQ(two.trajectories[2].rows.front(), -8);
  EXPECT_EQ(two.trajectories[2].rows.back(), 8);
  EXPECT_EQ(two.columns.front(), -7);
  // Online the trajectory ends at the query.
  EXPECT_EQ(ratvision::matching::sequenceShape(SequenceOptions{}, true).columns.back(), 0);
  EXPECT_EQ(ratvision::matching::sequenceShape(withMethod("cone"), true).columns.front(), -14);
}

TEST(Sequence, AgreesWithThePlainReferenceInTwoTraversals) {
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    const Columns d = twoTraversals(90, 60, 7);
    expectAgreement(withMethod(method), {90, 60, false, 0}, d, method);
  }
}

TEST(Sequence, AgreesWithThePlainReferenceOnOneSequence) {
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    const Columns d = oneSequence(120, 12, 11);
    expectAgreement(withMethod(method), {120, 120, true, 12}, d, method);
  }
}

TEST(Sequence, AgreesWithThePlainReferenceOffItsDefaults) {
  SequenceOptions o;
  o.ds = 6;
  o.vmin = 0.5;
  o.vmax = 1.5;
  o.contrast_window = 4;
  o.uniqueness_window = 0;
  expectAgreement(o, {40, 30, false, 0}, twoTraversals(40, 30, 3), "openseqslam ds 6");
  o.method = "traj";
  o.v_step = 0.25;
  expectAgreement(o, {40, 30, false, 0}, twoTraversals(40, 30, 3), "traj ds 6");
  o.contrast_window = 0;
  expectAgreement(o, {50, 50, true, 5}, oneSequence(50, 5, 5), "traj online without enhancement");
}

// Small integer distances without enhancement tie everywhere, and every
// sum is exact: ties go to the lowest reference (MATLAB's min takes the
// first), in the ranking and in each column's best reference.
TEST(Sequence, TiesGoToTheLowestReferenceAsInMatlab) {
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    SequenceOptions o = withMethod(method);
    o.contrast_window = 0;
    Columns two = twoTraversals(70, 50, 9), one = oneSequence(90, 8, 9);
    for (Columns* d : {&two, &one})
      for (auto& c : *d)
        for (double& x : c) x = std::round(3.0 * x + 1.0);
    expectAgreement(o, {70, 50, false, 0}, two, std::string(method) + " two traversals, ties");
    expectAgreement(o, {90, 90, true, 8}, one, std::string(method) + " one sequence, ties");
  }
}

// Online: a query's result depends on no frame after it, so a run cut
// after frame t gives every query up to t the same answer, and no
// trajectory cell lies after the query or within min_gap of its column.
TEST(Sequence, OneSequenceIsOnline) {
  const size_t frames = 100, gap = 10;
  const Columns d = oneSequence(frames, gap, 2);
  for (const char* method : {"openseqslam", "traj", "cone", "hybrid"}) {
    const SequenceOptions o = withMethod(method);
    const auto all = runMatcher(o, {frames, frames, true, gap}, d, 5);
    const size_t cut = 70;
    const auto part = runMatcher(o, {cut, cut, true, gap}, Columns(d.begin(), d.begin() + cut), 5);
    size_t with_trajectory = 0;
    for (size_t q = 0; q < cut; ++q) {
      ASSERT_EQ(part[q].matches.best.size(), all[q].matches.best.size()) << method << " " << q;
      for (size_t i = 0; i < part[q].matches.best.size(); ++i) {
        EXPECT_EQ(part[q].matches.best[i].id, all[q].matches.best[i].id) << method << " " << q;
        EXPECT_EQ(part[q].matches.best[i].error, all[q].matches.best[i].error) << method << " " << q;
      }
    }
    for (size_t q = 0; q < frames; ++q) {
      const auto& t = all[q].trajectory;
      with_trajectory += !t.empty();
      for (size_t k = 0; k < t.size(); ++k) {
        const size_t column = all[q].first_column + k;
        EXPECT_LE(column, q) << method;
        EXPECT_GE(t[k], 0) << method;
        EXPECT_LT(static_cast<size_t>(t[k]) + gap, column) << method << ": query " << q << ", point " << k;
      }
    }
    EXPECT_GT(with_trajectory, frames / 2) << method;
  }
}

// The planted revisit is found: every searched query of the second half
// has its revisit (frame - half) as the best reference, within one frame.
TEST(Sequence, FindsThePlantedRevisit) {
  const size_t frames = 120, gap = 12;
  const auto got = runMatcher(SequenceOptions{}, {frames, frames, true, gap}, oneSequence(frames, gap, 4), 1);
  size_t found = 0, searched = 0;
  for (size_t q = 70; q < frames; ++q) {
    if (got[q].matches.best.empty()) continue;
    ++searched;
    found += std::abs(static_cast<long>(got[q].matches.best[0].id) - static_cast<long>(q - frames / 2)) <= 1;
  }
  EXPECT_GT(searched, 40u);
  EXPECT_EQ(found, searched);
}

std::string configError(const SequenceOptions& o, const SequencePosing& p = {100, 100, false, 0}) {
  try {
    SequenceMatcher m(o, p, 1);
  } catch (const ratvision::Error& e) {
    EXPECT_EQ(e.kind(), ratvision::ErrorKind::kConfig) << e.what();
    return e.what();
  }
  return "";
}

TEST(SequenceOptions, BadOptionsAreOneLineNamingTheKey) {
  SequenceOptions o;
  o.ds = 0;
  EXPECT_EQ(configError(o), "sequence: key 'ds' = 0 is out of range [2, 10000]");
  o = {};
  o.ds = 7;
  EXPECT_EQ(configError(o), "sequence: key 'ds' = 7 must be even for method openseqslam (OpenSeqSLAM rounds an odd ds up)");
  o.method = "traj";
  EXPECT_EQ(configError(o), "");  // OpenSeqSLAM2.0 takes any ds
  o = {};
  o.vmin = 1.3;
  EXPECT_EQ(configError(o), "sequence: key 'vmin' = 1.3 is above 'vmax' = 1.2");
  o = {};
  o.vmin = std::nan("");
  EXPECT_NE(configError(o).find("key 'vmin'"), std::string::npos);
  o = {};
  o.vmin = 0.4;
  EXPECT_EQ(configError(o), "sequence: key 'vmin' = 0.4 is below 0.5, where OpenSeqSLAM's match (start + ds/2) can lie beyond the trajectory");
  o.method = "traj";
  EXPECT_EQ(configError(o), "");
  o = {};
  o.threshold = 1.0;
  EXPECT_EQ(configError(o), "sequence: key 'threshold' = 1 would claim every query, also those with no distinct rival (score 1)");
  o = {};
  o.method = "seq";
  EXPECT_EQ(configError(o), "sequence: key 'method' = \"seq\" is not one of openseqslam, traj, cone, hybrid");
  o = {};
  o.contrast_window = 5;
  EXPECT_EQ(configError(o), "sequence: key 'contrast_window' = 5 must be even (both references take +-window/2 references)");
  o = {};
  o.uniqueness_window = -2;
  EXPECT_EQ(configError(o), "sequence: key 'uniqueness_window' = -2 is out of range [0, 1000000]");
}

TEST(SequenceOptions, WindowsLargerThanTheDataAreRefused) {
  SequenceOptions o;
  o.contrast_window = 20;
  EXPECT_EQ(configError(o, {12, 40, false, 0}), "sequence: key 'contrast_window' = 20 is larger than the data's 12 references");
  o = {};
  o.uniqueness_window = 40;
  EXPECT_EQ(configError(o, {30, 40, false, 0}), "sequence: key 'uniqueness_window' = 40 is larger than the data's 30 references");
  o = {};
  o.ds = 20;
  EXPECT_EQ(configError(o, {40, 12, false, 0}), "sequence: key 'ds' = 20 needs at least 21 queries; the data has 12");
  EXPECT_EQ(configError(SequenceOptions{}, {40, 40, false, 0}), "");
}

TEST(Sequence, ColumnsOfTheWrongLengthOrNotFiniteAreInputErrors) {
  SequenceMatcher m(SequenceOptions{}, {30, 30, true, 5}, 1);
  EXPECT_THROW(m.addColumn({1.0}), ratvision::Error);  // column 0 has no references
  SequenceMatcher n(SequenceOptions{}, {30, 30, false, 0}, 1);
  std::vector<double> c(30, 1.0);
  c[3] = std::nan("");
  try {
    n.addColumn(c);
    FAIL();
  } catch (const ratvision::Error& e) {
    EXPECT_EQ(e.kind(), ratvision::ErrorKind::kInput);
    EXPECT_STREQ(e.what(), "sequence: query column 0, reference 3: distance is not finite");
  }
  SequenceMatcher short_run(SequenceOptions{}, {30, 30, false, 0}, 1);
  EXPECT_THROW(short_run.finish(), ratvision::Error);
}

}  // namespace
