#include "eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "common/error.h"

namespace ratvision::eval {
namespace {

using datasets::GroundTruth;
using matching::LearningEvent;
using matching::Match;
using matching::QueryMatches;

QueryMatches qm(uint32_t query, uint32_t ref_end, std::vector<std::pair<uint32_t, double>> best) {
  QueryMatches out{query, ref_end, {}};
  for (auto [id, d] : best) out.best.push_back(Match{id, d, 0});
  return out;
}

// Two traversals, 8 queries x 10 refs; query q's true ref is q.
//   q0 best 0 @0.1 (true)            q1 best 5 @0.2 (false), rank 2 is its true ref 1
//   q2 best 2 @0.2 (true, tie)       q3 best 7 @0.4 (no ground truth: false)
//   q4 best 9 @0.5 (false), its true ref 4 at rank 6
//   q5 no candidates (ref_end 0), a true pair that is not reachable
//   q6 best 6 @0.6 (true)            q7 not passed in at all
struct HandCase {
  GroundTruth gt{8, 10};
  std::vector<QueryMatches> matches;
  HandCase() {
    for (uint32_t q : {0u, 1u, 2u, 4u, 5u, 6u, 7u}) gt.add(q, q == 5 ? 3 : q);
    matches = {qm(0, 10, {{0, 0.1}}),
               qm(1, 10, {{5, 0.2}, {1, 0.25}}),
               qm(2, 10, {{2, 0.2}}),
               qm(3, 10, {{7, 0.4}}),
               qm(4, 10, {{9, 0.5}, {8, 0.6}, {7, 0.7}, {6, 0.8}, {5, 0.9}, {4, 1.0}}),
               qm(5, 0, {}),
               qm(6, 10, {{6, 0.6}})};
  }
};

TEST(EvaluateRetrieval, HandComputedCurve) {
  HandCase c;
  const RetrievalMetrics m = evaluateRetrieval(c.matches, c.gt, 0.3);
  EXPECT_EQ(m.queries, 6u);
  EXPECT_EQ(m.queries_with_gt, 5u);  // q0 q1 q2 q4 q6; q5 unreachable, q7 not passed
  // Cumulative (TP, FP): 0.1 (1,0); 0.2 (2,1) both tied queries at once; 0.4 (2,2);
  // 0.5 (2,3); 0.6 (3,3).
  const std::vector<PrPoint> want = {{0.1, 1.0, 0.2},
                                     {0.2, 2.0 / 3.0, 0.4},
                                     {0.4, 0.5, 0.4},
                                     {0.5, 0.4, 0.4},
                                     {0.6, 0.5, 0.6}};
  ASSERT_EQ(m.curve.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_DOUBLE_EQ(m.curve[i].threshold, want[i].threshold) << i;
    EXPECT_DOUBLE_EQ(m.curve[i].precision, want[i].precision) << i;
    EXPECT_DOUBLE_EQ(m.curve[i].recall, want[i].recall) << i;
  }
  // From (0, 1): 0.2*(1+1)/2 + 0.2*(1+2/3)/2 + 0 + 0 + 0.2*(0.4+0.5)/2.
  EXPECT_NEAR(m.auc, 0.2 + 1.0 / 6.0 + 0.09, 1e-12);
  EXPECT_DOUBLE_EQ(m.r_at_100p, 0.2);
  EXPECT_NEAR(m.max_f1, 6.0 / 11.0, 1e-12);  // at (0.5, 0.6)
  EXPECT_DOUBLE_EQ(m.recall_at_1, 0.6);
  EXPECT_DOUBLE_EQ(m.recall_at_5, 0.8);
  EXPECT_DOUBLE_EQ(m.recall_at_10, 1.0);
  EXPECT_DOUBLE_EQ(m.threshold, 0.3);
  EXPECT_DOUBLE_EQ(m.precision_at_threshold, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.recall_at_threshold, 0.4);
}

TEST(EvaluateRetrieval, NoPredictionAtThresholdGivesZeroPrecision) {
  HandCase c;
  const RetrievalMetrics m = evaluateRetrieval(c.matches, c.gt, 0.05);
  EXPECT_EQ(m.precision_at_threshold, 0.0);
  EXPECT_EQ(m.recall_at_threshold, 0.0);
  const RetrievalMetrics all = evaluateRetrieval(c.matches, c.gt, 0.6);  // inclusive
  EXPECT_DOUBLE_EQ(all.precision_at_threshold, 0.5);
  EXPECT_DOUBLE_EQ(all.recall_at_threshold, 0.6);
}

TEST(EvaluateRetrieval, AucStartsAtFirstPrecisionNotAtOne) {
  // First point (precision 0.5, recall 0.5): area 0.5 * 0.5, not 0.5 * 0.75.
  GroundTruth gt(2, 2);
  gt.add(0, 0);
  gt.add(1, 1);
  const auto m = evaluateRetrieval({qm(0, 2, {{0, 1.0}}), qm(1, 2, {{0, 1.0}})}, gt, 1.0);
  ASSERT_EQ(m.curve.size(), 1u);
  EXPECT_DOUBLE_EQ(m.curve[0].precision, 0.5);
  EXPECT_DOUBLE_EQ(m.auc, 0.25);
  EXPECT_EQ(m.r_at_100p, 0.0);  // no point of precision 1
}

TEST(EvaluateRetrieval, EmptyBestWithReachablePairIsAMiss) {
  GroundTruth gt(2, 3);
  gt.add(0, 0);
  gt.add(1, 1);
  const auto m = evaluateRetrieval({qm(0, 3, {{0, 0.5}}), qm(1, 3, {})}, gt, 1.0);
  EXPECT_EQ(m.queries, 1u);
  EXPECT_EQ(m.queries_with_gt, 2u);
  EXPECT_DOUBLE_EQ(m.recall_at_threshold, 0.5);
  EXPECT_DOUBLE_EQ(m.recall_at_1, 0.5);
}

TEST(EvaluateRetrieval, EmptyInputGivesZeros) {
  const auto m = evaluateRetrieval({}, GroundTruth(3, 3), 1.0);
  EXPECT_TRUE(m.curve.empty());
  EXPECT_EQ(m.auc, 0.0);
  EXPECT_EQ(m.max_f1, 0.0);
  EXPECT_EQ(m.recall_at_1, 0.0);
}

TEST(EvaluateRetrieval, RejectsBadInput) {
  GroundTruth gt(3, 4);
  auto kind = [&](const std::vector<QueryMatches>& ms, double tau) {
    try {
      evaluateRetrieval(ms, gt, tau);
    } catch (const Error& e) {
      return static_cast<int>(e.kind());
    }
    return 0;
  };
  const int input = static_cast<int>(ErrorKind::kInput);
  EXPECT_EQ(kind({qm(3, 4, {{0, 1.0}})}, 1.0), input);                 // query beyond gt
  EXPECT_EQ(kind({qm(0, 4, {{0, 1.0}}), qm(0, 4, {})}, 1.0), input);   // listed twice
  EXPECT_EQ(kind({qm(0, 2, {{2, 1.0}})}, 1.0), input);                 // ref not eligible
  EXPECT_EQ(kind({qm(0, 5, {})}, 1.0), input);                         // ref_end beyond gt
  EXPECT_EQ(kind({qm(0, 4, {{0, 2.0}, {1, 1.0}})}, 1.0), input);       // not ascending
  EXPECT_EQ(kind({qm(0, 4, {{0, std::nan("")}})}, 1.0), input);        // NaN distance
  EXPECT_EQ(kind({qm(0, 4, {{0, 1.0}})}, std::nan("")), static_cast<int>(ErrorKind::kConfig));
}

// The slow way: every threshold, every query.
TEST(EvaluateRetrieval, MatchesBruteForceOnRandomData) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const uint32_t nq = 150;
    const uint32_t nr = 120;
    GroundTruth gt(nq, nr);
    for (int i = 0; i < 300; ++i) gt.add(rng() % nq, rng() % nr);
    std::vector<QueryMatches> matches;
    for (uint32_t q = 0; q < nq; ++q) {
      if (rng() % 10 == 0) continue;  // some queries not passed in
      const uint32_t ref_end = rng() % 8 == 0 ? 0 : 1 + rng() % nr;
      QueryMatches m{q, ref_end, {}};
      const size_t k = ref_end == 0 ? 0 : std::min<size_t>(ref_end, rng() % 12);
      std::vector<uint32_t> ids(ref_end);
      for (uint32_t i = 0; i < ref_end; ++i) ids[i] = i;
      std::shuffle(ids.begin(), ids.end(), rng);
      std::vector<double> ds;
      for (size_t i = 0; i < k; ++i) ds.push_back(static_cast<double>(rng() % 20) / 4.0);  // ties
      std::sort(ds.begin(), ds.end());
      for (size_t i = 0; i < k; ++i) m.best.push_back(Match{ids[i], ds[i], 0});
      matches.push_back(m);
    }
    const double tau = 2.0;
    const RetrievalMetrics got = evaluateRetrieval(matches, gt, tau);

    size_t with_gt = 0;
    std::set<double> thresholds;
    for (const auto& m : matches) {
      bool reach = false;
      for (uint32_t r = 0; r < m.ref_end; ++r) reach = reach || gt.contains(m.query, r);
      with_gt += reach;
      if (!m.best.empty()) thresholds.insert(m.best[0].error);
    }
    ASSERT_EQ(got.queries_with_gt, with_gt);
    auto prAt = [&](double t) {
      size_t tp = 0, fp = 0;
      for (const auto& m : matches) {
        if (m.best.empty() || m.best[0].error > t) continue;
        (gt.contains(m.query, m.best[0].id) ? tp : fp)++;
      }
      return PrPoint{t, tp + fp ? double(tp) / double(tp + fp) : 0.0,
                     with_gt ? double(tp) / double(with_gt) : 0.0};
    };
    ASSERT_EQ(got.curve.size(), thresholds.size());
    size_t i = 0;
    double auc = 0, r100 = 0, f1 = 0, prev_r = 0, prev_p = prAt(*thresholds.begin()).precision;
    for (double t : thresholds) {
      const PrPoint want = prAt(t);
      EXPECT_DOUBLE_EQ(got.curve[i].threshold, t);
      EXPECT_DOUBLE_EQ(got.curve[i].precision, want.precision);
      EXPECT_DOUBLE_EQ(got.curve[i].recall, want.recall);
      auc += (want.recall - prev_r) * (want.precision + prev_p) / 2;
      prev_r = want.recall;
      prev_p = want.precision;
      if (want.precision == 1.0) r100 = std::max(r100, want.recall);
      if (want.precision + want.recall > 0) {
        f1 = std::max(f1, 2 * want.precision * want.recall / (want.precision + want.recall));
      }
      ++i;
    }
    EXPECT_NEAR(got.auc, auc, 1e-12);
    // Every best match predicted: the last point's recall is recall@1.
    EXPECT_DOUBLE_EQ(got.curve.back().recall, got.recall_at_1);
    EXPECT_DOUBLE_EQ(got.r_at_100p, r100);
    EXPECT_NEAR(got.max_f1, f1, 1e-12);
    EXPECT_DOUBLE_EQ(got.precision_at_threshold, prAt(tau).precision);
    EXPECT_DOUBLE_EQ(got.recall_at_threshold, prAt(tau).recall);
    for (size_t k : {1u, 5u, 10u}) {
      size_t hits = 0;
      for (const auto& m : matches) {
        bool hit = false;
        for (size_t j = 0; j < m.best.size() && j < k; ++j) {
          hit = hit || gt.contains(m.query, m.best[j].id);
        }
        hits += hit;
      }
      const double want = with_gt ? double(hits) / double(with_gt) : 0.0;
      const double have = k == 1 ? got.recall_at_1 : k == 5 ? got.recall_at_5 : got.recall_at_10;
      EXPECT_DOUBLE_EQ(have, want) << "k " << k;
      EXPECT_DOUBLE_EQ(recallAtK(matches, gt, k), want);
    }
  }
}

LearningEvent ev(uint32_t frame, uint32_t id, bool is_new) {
  return LearningEvent{frame, id, is_new, is_new && frame == 0 ? INFINITY : 0.5};
}

// min_gap 2. Templates (ids 10..14 so they need not be dense); a claim is
// judged by the frame that created its template:
//   f0 new A   f1 new B   f2 B (created 1 frame ago: no claim)   f3 new C   f4 new D
//   f5 A: claim, gt (5,0) and 0 created A -> TP
//   f6 B: claim, gt (6,2) only; frame 2 only matched B, frame 1 made it -> FP
//   f7 C: claim, no gt -> FP
//   f8 D: claim, gt (8,1) is B's creator, not D's -> FP, and 8 is expected -> FN
//   f9 D: claim, gt (9,8) within the gap, (9,4) no pair -> FP, 9 not expected
//   f10 new E  f11 E (within the gap: no claim), gt (11,5) reachable -> FN
// gt (1,0) and (2,0): frames t <= min_gap, never expected (no unsigned wrap).
// (The old "any frame of the template" rule made f6 a TP through frame 2.)
TEST(EvaluateLearning, HandCountedClaims) {
  const uint32_t A = 10, B = 11, C = 12, D = 13, E = 14;
  const std::vector<LearningEvent> events = {ev(0, A, true),  ev(1, B, true),  ev(2, B, false),
                                             ev(3, C, true),  ev(4, D, true),  ev(5, A, false),
                                             ev(6, B, false), ev(7, C, false), ev(8, D, false),
                                             ev(9, D, false), ev(10, E, true), ev(11, E, false)};
  GroundTruth gt(12, 12);
  for (auto [q, r] : std::vector<std::pair<uint32_t, uint32_t>>{
           {1, 0}, {2, 0}, {5, 0}, {6, 2}, {8, 1}, {9, 8}, {11, 5}}) {
    gt.add(q, r);
  }
  std::vector<LoopClaim> claims;
  const LearningMetrics m = evaluateLearning(events, gt, 2, &claims);
  EXPECT_EQ(m.expected, 4u);  // 5, 6, 8, 11
  EXPECT_EQ(m.tp, 1u);        // 5
  EXPECT_EQ(m.fp, 4u);        // 6, 7, 8, 9
  EXPECT_EQ(m.fn, 3u);        // 6, 8, 11
  EXPECT_DOUBLE_EQ(m.precision, 0.2);
  EXPECT_DOUBLE_EQ(m.recall, 0.25);
  EXPECT_EQ(m.templates, 5u);
  ASSERT_EQ(claims.size(), 5u);
  EXPECT_EQ(claims[1].frame, 6u);
  EXPECT_EQ(claims[1].template_frame, 1u);
  EXPECT_EQ(claims[1].verdict, ClaimVerdict::kFalse);
  // Chance: each claim on the template of a random frame among the eligible
  // (frames 0..t-3): f5 1/3 ((5,0)), f6 1/4 ((6,2)), f7 0/5, f8 1/6
  // ((8,1)), f9 0/7 ((9,8) lies within the gap).
  const double chance_tp = 1.0 / 3 + 1.0 / 4 + 0.0 + 1.0 / 6 + 0.0;
  EXPECT_NEAR(m.chance_precision, chance_tp / 5, 1e-12);
  EXPECT_NEAR(m.chance_recall, chance_tp / 4, 1e-12);

  // With no gap, f2 claims B (made by 1; gt (2,0) is A's: FP), f9 claims D
  // (made by 4; (9,8) is no help: FP) and f11 claims E (FP); frames 1, 2, 9
  // become expected.
  const LearningMetrics g0 = evaluateLearning(events, gt, 0);
  EXPECT_EQ(g0.expected, 7u);
  EXPECT_EQ(g0.tp, 1u);  // 5
  EXPECT_EQ(g0.fp, 6u);  // 2, 6, 7, 8, 9, 11
  EXPECT_EQ(g0.fn, 6u);
}

TEST(EvaluateLearning, SoftPairsAreSetAsideAndCountForNothing) {
  // gap 1. f0 new A, f1 new B, f2 new C, f3 A (claim, (3,0) hard: TP),
  // f4 B (claim, (4,1) soft only: set aside), f5 C (claim, (5,2) soft, but
  // (5,0) hard: frame 5 is expected, and its claim on C is set aside).
  GroundTruth gt(6, 6);
  gt.add(3, 0);
  gt.add(4, 1, false);
  gt.add(5, 2, false);
  gt.add(5, 0);
  const std::vector<LearningEvent> events = {ev(0, 0, true),  ev(1, 1, true),  ev(2, 2, true),
                                             ev(3, 0, false), ev(4, 1, false), ev(5, 2, false)};
  std::vector<LoopClaim> claims;
  const LearningMetrics m = evaluateLearning(events, gt, 1, &claims);
  EXPECT_EQ(m.tp, 1u);
  EXPECT_EQ(m.fp, 0u);
  EXPECT_EQ(m.soft_claims, 2u);
  EXPECT_EQ(m.expected, 2u);  // 3 and 5; frame 4 has only a soft pair
  EXPECT_EQ(m.fn, 1u);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 0.5);
  ASSERT_EQ(claims.size(), 3u);
  EXPECT_EQ(claims[1].verdict, ClaimVerdict::kSoft);
  // Chance: f3 draws from 0..1 (1 hard of 2); f4 from 0..2 (none hard, 1
  // soft); f5 from 0..3 (1 hard, 1 soft): tp 1/2 + 0 + 1/4 over scored
  // claims (1 - 0) + (1 - 1/3) + (1 - 1/4).
  EXPECT_NEAR(m.chance_precision, 0.75 / (1.0 + 2.0 / 3 + 0.75), 1e-12);
  EXPECT_NEAR(m.chance_recall, 0.75 / 2, 1e-12);
}

TEST(EvaluateLearning, ReferenceTraversalClaimsAreCountedApart) {
  // Two traversals of 3 frames as one sequence, gap 0: frames 0-2 the
  // reference. f2 matches f0's template: a reference claim (the ground
  // truth says nothing of reference pairs), neither TP nor FP. Query frames
  // 3-5 revisit 0-2; f3 matches A (TP), f4 makes C, f5 matches C (made by
  // f4: (5,4) is no pair, FP).
  GroundTruth two(3, 3);
  for (uint32_t q = 0; q < 3; ++q) two.add(q, q);
  const GroundTruth gt = two.asOneSequence();
  const std::vector<LearningEvent> events = {ev(0, 0, true),  ev(1, 1, true),  ev(2, 0, false),
                                             ev(3, 0, false), ev(4, 2, true),  ev(5, 2, false)};
  std::vector<LoopClaim> claims;
  const LearningMetrics m = evaluateLearning(events, gt, 0, &claims, 3);
  EXPECT_EQ(m.reference_claims, 1u);
  EXPECT_EQ(m.tp, 1u);
  EXPECT_EQ(m.fp, 1u);  // f5 on C, made by f4: (5,4) is no pair
  EXPECT_EQ(m.expected, 3u);
  ASSERT_EQ(claims.size(), 3u);
  EXPECT_EQ(claims[0].verdict, ClaimVerdict::kReference);
  // Without reference frames the same claim is a false positive.
  EXPECT_EQ(evaluateLearning(events, gt, 0).fp, 2u);
}

TEST(EvaluateLearning, NoClaimsGivesZeroPrecision) {
  GroundTruth gt(3, 3);
  gt.add(2, 0);
  const auto m = evaluateLearning({ev(0, 0, true), ev(1, 1, true), ev(2, 2, true)}, gt, 1);
  EXPECT_EQ(m.expected, 1u);
  EXPECT_EQ(m.fn, 1u);
  EXPECT_EQ(m.precision, 0.0);
  EXPECT_EQ(m.recall, 0.0);
  EXPECT_EQ(m.templates, 3u);
}

TEST(EvaluateLearning, BlankFramesNeverClaimButCanBeMissed) {
  // gap 1: frame 3 revisits frame 0 and would match its template, but is
  // blank; frame 4 revisits frame 1 and matches it.
  GroundTruth gt(5, 5);
  gt.add(3, 0);
  gt.add(4, 1);
  const std::vector<LearningEvent> events = {ev(0, 0, true), ev(1, 1, true), ev(2, 2, true),
                                             ev(3, matching::kBlankTemplate, false), ev(4, 1, false)};
  const LearningMetrics m = evaluateLearning(events, gt, 1);
  EXPECT_EQ(m.expected, 2u);
  EXPECT_EQ(m.tp, 1u);
  EXPECT_EQ(m.fp, 0u);
  EXPECT_EQ(m.fn, 1u);
  EXPECT_EQ(m.templates, 3u);  // the reserved blank template is not a learnt one
}

TEST(EvaluateLearning, RejectsBadEvents) {
  GroundTruth gt(4, 4);
  auto throwsInput = [&](const std::vector<LearningEvent>& events) {
    try {
      evaluateLearning(events, gt, 0);
    } catch (const Error& e) {
      return e.kind() == ErrorKind::kInput;
    }
    return false;
  };
  EXPECT_TRUE(throwsInput({ev(0, 0, true), ev(2, 1, true), ev(1, 2, true)}));  // out of order
  EXPECT_TRUE(throwsInput({ev(0, 0, true), ev(0, 1, true)}));   // frame twice
  EXPECT_TRUE(throwsInput({ev(0, 0, true), ev(1, 0, true)}));   // id reused
  EXPECT_TRUE(throwsInput({ev(0, 0, true), ev(1, 5, false)}));  // unknown template
  EXPECT_TRUE(throwsInput({ev(0, 0, true), ev(1, 0, false), ev(2, 0, false), ev(3, 0, false),
                           ev(4, 0, false)}));  // more frames than ground truth
}

TEST(EvaluateLearning, MatchesBruteForceOnRandomData) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const uint32_t n = 300;
    const size_t gap = rng() % 20;
    const uint32_t reference_frames = trial % 2 ? 0 : rng() % 100;
    GroundTruth gt(n, n);
    std::set<std::pair<uint32_t, uint32_t>> hard, any;
    for (int i = 0; i < 600; ++i) {
      const uint32_t t = 1 + rng() % (n - 1);
      const uint32_t r = rng() % t;
      const bool is_hard = rng() % 3 != 0;
      gt.add(t, r, is_hard);
      any.insert({t, r});
      if (is_hard) hard.insert({t, r});
    }
    std::vector<LearningEvent> events;
    std::vector<uint32_t> assigned, created_at;
    for (uint32_t t = 0; t < n; ++t) {
      const bool is_new = t == 0 || rng() % 3 == 0;
      const uint32_t id =
          is_new ? static_cast<uint32_t>(created_at.size()) : rng() % created_at.size();
      if (is_new) created_at.push_back(t);
      events.push_back(ev(t, id, is_new));
      assigned.push_back(id);
    }
    size_t expected = 0, tp = 0, fp = 0, fn = 0, soft = 0, reference = 0;
    for (uint32_t t = 0; t < n; ++t) {
      bool reach = false;
      for (uint32_t r = 0; r < t; ++r) reach = reach || (t - r > gap && hard.count({t, r}) && t >= reference_frames);
      expected += reach;
      const uint32_t k = assigned[t];
      if (events[t].is_new || t - created_at[k] <= gap) {
        fn += reach;  // a reachable loop with no claim is missed
        continue;
      }
      if (t < reference_frames) {
        ++reference;
        continue;
      }
      const std::pair<uint32_t, uint32_t> pair{t, created_at[k]};
      const bool ok = hard.count(pair) > 0;
      if (ok) {
        ++tp;
      } else if (any.count(pair)) {
        ++soft;
      } else {
        ++fp;
      }
      fn += reach && !ok;  // a false or soft claim misses the loop too
    }
    const LearningMetrics m = evaluateLearning(events, gt, gap, nullptr, reference_frames);
    EXPECT_EQ(m.expected, expected);
    EXPECT_EQ(m.tp, tp);
    EXPECT_EQ(m.fp, fp);
    EXPECT_EQ(m.soft_claims, soft);
    EXPECT_EQ(m.reference_claims, reference);
    EXPECT_EQ(m.fn, fn);  // counted frame by frame, not as expected - tp
    EXPECT_EQ(m.templates, created_at.size());
  }
}

TEST(EvaluateRetrieval, SoftOnlyMatchesAreSetAsideFromTheRanking) {
  // 3 queries x 6 refs; hard pairs (q, 2q), soft (0,1) and (1,3).
  //   q0: 1 @0.1 (soft, set aside), 0 @0.2 (hard): its best is a true 0 @0.2
  //   q1: 3 @0.1 (soft), 5 @0.3 (no pair): its best is a false 5 @0.3; 2 at rank 2
  //   q2: 4 @0.4 (hard)
  GroundTruth gt(3, 6);
  for (uint32_t q = 0; q < 3; ++q) gt.add(q, 2 * q);
  gt.add(0, 1, false);
  gt.add(1, 3, false);
  const std::vector<QueryMatches> ms = {qm(0, 6, {{1, 0.1}, {0, 0.2}}), qm(1, 6, {{3, 0.1}, {5, 0.3}, {2, 0.35}}),
                                        qm(2, 6, {{4, 0.4}})};
  const RetrievalMetrics m = evaluateRetrieval(ms, gt, 0.25, 2);
  EXPECT_EQ(m.soft_matches, 2u);
  EXPECT_EQ(m.queries, 3u);
  EXPECT_EQ(m.queries_with_gt, 3u);
  ASSERT_EQ(m.curve.size(), 3u);  // 0.2 (1,0), 0.3 (1,1), 0.4 (2,1)
  EXPECT_DOUBLE_EQ(m.curve[0].threshold, 0.2);
  EXPECT_DOUBLE_EQ(m.curve[1].precision, 0.5);
  EXPECT_DOUBLE_EQ(m.curve[2].recall, 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.recall_at_1, 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.recall_at_n[1], 1.0);  // q1's hard ref is second once the soft one is set aside
  EXPECT_TRUE(std::isnan(m.recall_at_5));    // only 2 ranks kept
  EXPECT_DOUBLE_EQ(m.precision_at_n[0], 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.precision_at_n[1], (0.5 + 0.5 + 0.5) / 3);
  EXPECT_DOUBLE_EQ(m.precision_at_threshold, 1.0);  // q0 at 0.2 only
  // EP: precision at the lowest recall (1) plus R@100P (1/3), halved.
  EXPECT_DOUBLE_EQ(m.extended_precision, (1.0 + 1.0 / 3) / 2);
  EXPECT_EQ(maxSoftOnlyRefs(gt), 1u);
  // Without the soft marks, q0 and q1 would be true at 0.1.
  GroundTruth all_hard(3, 6);
  for (uint32_t q = 0; q < 3; ++q) all_hard.add(q, 2 * q);
  all_hard.add(0, 1);
  all_hard.add(1, 3);
  EXPECT_DOUBLE_EQ(evaluateRetrieval(ms, all_hard, 0.25).recall_at_1, 1.0);
}

TEST(EvaluateRetrieval, ChanceRecallIsExactAndTheCurvesChanceIsSeeded) {
  // q0: 10 eligible refs, 1 hard: chance R@N = N/10. q1: 10 refs, 2 hard, 2
  // soft: a random ranking of the 8 non-soft refs: R@1 = 2/8, R@2 = 1 -
  // (6/8)(5/7) = 13/28. q2: no pair, not in the recall's denominator.
  GroundTruth gt(3, 10);
  gt.add(0, 3);
  gt.add(1, 4);
  gt.add(1, 5);
  gt.add(1, 6, false);
  gt.add(1, 7, false);
  const std::vector<QueryMatches> ms = {qm(0, 10, {{3, 0.1}}), qm(1, 10, {{0, 0.2}}), qm(2, 10, {{0, 0.3}})};
  const RetrievalMetrics m = evaluateRetrieval(ms, gt, 1.0);
  EXPECT_DOUBLE_EQ(m.chance.recall_at_1, (0.1 + 0.25) / 2);
  EXPECT_DOUBLE_EQ(m.chance.recall_at_n[1], (0.2 + 13.0 / 28) / 2);
  EXPECT_DOUBLE_EQ(m.chance.recall_at_10, 1.0);  // every ref drawn
  EXPECT_DOUBLE_EQ(m.chance.precision_at_n[3], (0.1 + 0.25) / 2);
  // The curve's chance: a mean of seeded random rankings, the same every
  // time, and between nothing and the best possible.
  const RetrievalMetrics again = evaluateRetrieval(ms, gt, 1.0);
  EXPECT_EQ(m.chance.auc, again.chance.auc);
  EXPECT_GT(m.chance.auc, 0.0);
  EXPECT_LT(m.chance.auc, 0.5);
}

TEST(EvaluateRetrieval, ARandomRankingScoresAtChance) {
  // 400 queries x 200 refs, one hard ref each; matches ranked at random.
  std::mt19937 rng(5);
  const uint32_t nq = 400, nr = 200;
  GroundTruth gt(nq, nr);
  for (uint32_t q = 0; q < nq; ++q) gt.add(q, q % nr);
  std::vector<QueryMatches> ms;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (uint32_t q = 0; q < nq; ++q) {
    std::vector<uint32_t> refs(nr);
    for (uint32_t r = 0; r < nr; ++r) refs[r] = r;
    std::shuffle(refs.begin(), refs.end(), rng);
    std::vector<std::pair<uint32_t, double>> best;
    double d = u(rng);
    for (size_t i = 0; i < kMaxRankN; ++i) best.push_back({refs[i], d += 1e-6});
    ms.push_back(qm(q, nr, best));
  }
  const RetrievalMetrics m = evaluateRetrieval(ms, gt, 0.5);
  EXPECT_NEAR(m.chance.recall_at_1, 1.0 / nr, 1e-15);
  EXPECT_NEAR(m.recall_at_1, m.chance.recall_at_1, 0.01);
  EXPECT_NEAR(m.recall_at_n[24], m.chance.recall_at_n[24], 0.04);
  EXPECT_NEAR(m.auc, m.chance.auc, 0.005);
}

// VPR_Tutorial (stschubert/VPR_Tutorial, evaluation/metrics.py) in this
// test's own loops: similarities S[ref][query] (higher is more similar),
// boolean hard and soft matrices. Cells only in the soft matrix take the
// lowest similarity of S. createPR(matching='single', n_thresh) takes each
// query's most similar ref and sweeps n_thresh thresholds evenly from the
// largest to the smallest similarity of S, starting the curve at (R 0, P 1);
// AUC is the trapezoid over (R, P); recallAt100precision the largest R with
// P 1; recallAtK keeps the queries with a hard ref and asks whether one of
// the K most similar refs is hard.
struct VprTutorial {
  std::vector<std::vector<double>> s;      // [ref][query]
  std::vector<std::vector<bool>> hard, soft;

  std::vector<std::vector<double>> softSetAside() const {
    double low = s[0][0];
    for (const auto& row : s)
      for (double v : row) low = std::min(low, v);
    auto out = s;
    for (size_t r = 0; r < s.size(); ++r)
      for (size_t q = 0; q < s[r].size(); ++q)
        if (soft[r][q] && !hard[r][q]) out[r][q] = low;
    return out;
  }
  void pr(int n_thresh, std::vector<double>& precision, std::vector<double>& recall) const {
    const auto m = softSetAside();
    const size_t nr = m.size(), nq = m[0].size();
    std::vector<double> best(nq);
    std::vector<bool> correct(nq);
    size_t positives = 0;
    for (size_t q = 0; q < nq; ++q) {
      size_t arg = 0;
      bool any = false;
      for (size_t r = 0; r < nr; ++r) {
        if (m[r][q] > m[arg][q]) arg = r;  // the first of equal maxima, as argmax
        any = any || hard[r][q];
      }
      best[q] = m[arg][q];
      correct[q] = hard[arg][q];
      positives += any;
    }
    const double hi = *std::max_element(best.begin(), best.end());
    const double lo = *std::min_element(best.begin(), best.end());
    precision = {1.0};
    recall = {0.0};
    for (int i = 0; i < n_thresh; ++i) {
      const double t = hi + (lo - hi) * i / (n_thresh - 1);
      size_t tp = 0, fp = 0;
      for (size_t q = 0; q < nq; ++q)
        if (best[q] >= t) (correct[q] ? tp : fp)++;
      precision.push_back(double(tp) / double(tp + fp));
      recall.push_back(double(tp) / double(positives));
    }
  }
  double recallAtK(size_t k) const {
    const auto m = softSetAside();
    size_t queries = 0, hits = 0;
    for (size_t q = 0; q < m[0].size(); ++q) {
      std::vector<size_t> order;
      bool any = false;
      for (size_t r = 0; r < m.size(); ++r) {
        order.push_back(r);
        any = any || hard[r][q];
      }
      if (!any) continue;
      ++queries;
      std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return m[a][q] > m[b][q]; });
      bool hit = false;
      for (size_t i = 0; i < k; ++i) hit = hit || hard[order[i]][q];
      hits += hit;
    }
    return double(hits) / double(queries);
  }
};

TEST(EvaluateRetrieval, AgreesWithVprTutorialsDefinitions) {
  // Integer similarities 0..99, distinct within each query, with 0 and 99
  // present: VPR_Tutorial's 100 thresholds are then 99, 98, ..., 0, every
  // distinct best value, and its curve has our points (and repeats).
  std::mt19937 rng(3);
  const size_t nr = 60, nq = 80;
  VprTutorial v;
  v.s.assign(nr, std::vector<double>(nq));
  v.hard.assign(nr, std::vector<bool>(nq, false));
  v.soft.assign(nr, std::vector<bool>(nq, false));
  std::vector<int> values(100);
  for (int i = 0; i < 100; ++i) values[i] = i;
  for (size_t q = 0; q < nq; ++q) {
    std::shuffle(values.begin(), values.end(), rng);
    if (q == 0) {  // S's extremes, 99 and 0, in query 0
      std::iter_swap(values.begin(), std::find(values.begin(), values.end(), 99));
      std::iter_swap(values.begin() + 1, std::find(values.begin(), values.end(), 0));
    }
    for (size_t r = 0; r < nr; ++r) v.s[r][q] = values[r];
    if (q >= 70) continue;  // queries without ground truth
    const size_t h = q % nr;
    v.hard[h][q] = true;
    for (size_t d : {1u, 2u}) {
      if (h + d < nr) v.soft[h + d][q] = true;
      if (h >= d) v.soft[h - d][q] = true;
    }
    v.soft[h][q] = true;
    if (q % 2 == 0) {  // half the queries find their place: the hard ref most similar
      size_t top = 0;
      for (size_t r = 0; r < nr; ++r)
        if (v.s[r][q] > v.s[top][q]) top = r;
      std::swap(v.s[top][q], v.s[h][q]);
    }
  }
  // Ours: distance 99 - S, every ref ranked, soft pairs as the hard column 0.
  GroundTruth gt(nq, nr);
  std::vector<QueryMatches> ms;
  for (size_t q = 0; q < nq; ++q) {
    std::vector<std::pair<uint32_t, double>> best;
    for (size_t r = 0; r < nr; ++r) {
      best.push_back({static_cast<uint32_t>(r), 99.0 - v.s[r][q]});
      if (v.hard[r][q] || v.soft[r][q]) gt.add(static_cast<uint32_t>(q), static_cast<uint32_t>(r), v.hard[r][q]);
    }
    std::sort(best.begin(), best.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    ms.push_back(qm(static_cast<uint32_t>(q), nr, best));
  }
  const RetrievalMetrics m = evaluateRetrieval(ms, gt, 10.0);

  std::vector<double> p, r;
  v.pr(100, p, r);
  // R@100P: equal.
  double r100 = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    if (p[i] == 1.0) r100 = std::max(r100, r[i]);
  EXPECT_DOUBLE_EQ(m.r_at_100p, r100);
  // Every point of ours is on their curve.
  for (const PrPoint& pt : m.curve) {
    bool found = false;
    for (size_t i = 0; i < p.size(); ++i) found = found || (p[i] == pt.precision && r[i] == pt.recall);
    EXPECT_TRUE(found) << pt.threshold;
  }
  // AUC: theirs starts at (0, 1), ours at (0, first precision); the one
  // difference is the first trapezoid's top: 0.5 * r1 * (1 - p1).
  double auc = 0.0;
  for (size_t i = 1; i < p.size(); ++i) auc += (r[i] - r[i - 1]) * (p[i] + p[i - 1]) / 2;
  const PrPoint& first = m.curve.front();
  EXPECT_NEAR(auc, m.auc + 0.5 * first.recall * (1.0 - first.precision), 1e-12);
  EXPECT_LT(first.precision, 1.0);  // the difference is tested, not zero
  // recall@K: equal for every K.
  for (size_t k = 1; k <= kMaxRankN; ++k) EXPECT_DOUBLE_EQ(m.recall_at_n[k - 1], v.recallAtK(k)) << k;
  EXPECT_GT(m.soft_matches, 0u);
}

}  // namespace
}  // namespace ratvision::eval
