// eval::runBenchmark and the run folder on tiny hand-made sequences where
// every answer is known by construction: which frames are eligible for
// which query (two traversals, one sequence with a minimum gap), blank and
// undecodable frames, the metrics counted by hand, results.json read back
// field by field, and the thread count.
#include "eval/benchmark.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "eval/result_files.h"
#include "eval/run_folder.h"
#include "tests/support/temp_dir.h"

namespace ratvision::eval {
namespace {

namespace fs = std::filesystem;
using datasets::GroundTruth;
using matching::StorePath;

// Frames served from memory. frame(i) of a listed index throws the project
// error of the listed kind, as a sequence does for a file it cannot decode.
class MemorySequence : public datasets::Sequence {
 public:
  explicit MemorySequence(std::vector<cv::Mat> frames, std::map<size_t, ErrorKind> bad = {})
      : frames_(std::move(frames)), bad_(std::move(bad)) {}
  size_t size() const override { return frames_.size(); }
  cv::Mat frame(size_t i) override {
    const auto it = bad_.find(i);
    if (it != bad_.end()) throw Error(it->second, frameLocation(i) + ": cannot decode image");
    return frames_.at(i).clone();
  }
  std::string frameName(size_t i) const override { return "mem" + std::to_string(i); }
  std::string source() const override { return "memory"; }

 private:
  std::vector<cv::Mat> frames_;
  std::map<size_t, ErrorKind> bad_;
};

// Uniform 8x4 grey frames: with profileSpec every one of the 4 cells is
// grey / 255, so two frames are |a - b| / 255 apart (the mean over the 4
// cells of the same difference).
std::vector<cv::Mat> flats(const std::vector<int>& greys) {
  std::vector<cv::Mat> out;
  for (int g : greys) out.push_back(cv::Mat1b(4, 8, static_cast<uint8_t>(g)));
  return out;
}

// The error of two flat frames, grey levels apart.
double levels(double grey_levels) { return grey_levels / 255.0; }

// Threshold 0.025 = 6.375 grey levels, far from every hand-made distance
// (the nearest are 5 and 12 levels). The learning mean gate (threshold +
// 0.005 = 7.65 levels) admits nothing the threshold rejects in these cases.
DescriptorSpec profileSpec(const std::string& label = "profile", double threshold = 0.025) {
  DescriptorSpec s;
  s.label = label;
  s.descriptor = "intensity_profile";
  s.source = "hand-made";
  s.options = {{"template_x_size", 4},
               {"template_y_size", 1},
               {"vt_normalisation", 0.0},
               {"vt_shift_match", 0},
               {"vt_match_threshold", threshold}};
  return s;
}

BenchmarkOptions optionsFor(StorePath path, size_t threads = 1) {
  BenchmarkOptions o;
  o.store_path = path;
  o.threads = threads;
  return o;
}

// The store path's precision: the fast path compares 8-bit templates.
double tolerance(StorePath path) { return path == StorePath::kExact ? 1e-12 : 1e-6; }

std::vector<uint32_t> ids(const matching::QueryMatches& qm) {
  std::vector<uint32_t> out;
  for (const auto& m : qm.best) out.push_back(m.id);
  return out;
}

// Plain reference ranking of flat frames: ascending |grey difference|, ties
// to the lower index, over candidates [0, end).
std::vector<uint32_t> rankByGrey(int query, const std::vector<int>& refs, size_t end) {
  std::vector<uint32_t> order;
  for (uint32_t r = 0; r < end; ++r) order.push_back(r);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return std::abs(query - refs[a]) < std::abs(query - refs[b]);
  });
  return order;
}

// Two traversals (grey levels):
//   refs    R0..R7 = 10 40 70 100 130 160 190 220
//   queries Q0 = 10  -> R0 at 0, true (0,0)
//           Q1 = 220 -> R7 at 0, true (1,7): its only true match is the LAST ref
//           Q2 = 72  -> R2 at 2, false; its true R3 (28) is rank 2
//           Q3 = 54  -> R1 at 14, false; no ground truth
//           Q4 = 250 -> R7 at 30, false; its true R1 (210) is rank 7
//           Q5 = 135 -> R4 at 5, true (5,4)
//           Q6 = 101 -> R3 at 1, false; its true R0 (91, after R6 at 89) is rank 7
//           Q7 = 172 -> R5 at 12, true (7,5)
struct TwoTraversals {
  const std::vector<int> refs = {10, 40, 70, 100, 130, 160, 190, 220};
  const std::vector<int> queries = {10, 220, 72, 54, 250, 135, 101, 172};
  MemorySequence ref{flats(refs)}, query{flats(queries)};
  GroundTruth gt{8, 8};
  TwoTraversals() {
    for (auto [q, r] : std::vector<std::pair<uint32_t, uint32_t>>{
             {0, 0}, {1, 7}, {2, 3}, {4, 1}, {5, 4}, {6, 0}, {7, 5}}) {
      gt.add(q, r);
    }
  }
  // min_gap 2 matters for learning only (refs then queries as one sequence
  // of 16 frames); retrieval of two traversals has no gap.
  Posing posing() { return Posing{&ref, &query, &gt, 2}; }
};

TEST(RunBenchmark, TwoTraversalsEveryReferenceIsEligibleTheLastOneToo) {
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    SCOPED_TRACE(matching::toString(path));
    TwoTraversals c;
    const BenchmarkResult res = runBenchmark({profileSpec()}, c.posing(), optionsFor(path));
    EXPECT_EQ(res.num_refs, 8u);
    EXPECT_EQ(res.num_queries, 8u);
    ASSERT_EQ(res.runs.size(), 1u);
    const DescriptorResult& r = res.runs[0];
    ASSERT_EQ(r.matches.size(), 8u);
    for (uint32_t q = 0; q < 8; ++q) {
      const auto& qm = r.matches[q];
      SCOPED_TRACE("query " + std::to_string(q));
      EXPECT_EQ(qm.query, q);
      EXPECT_EQ(qm.ref_end, 8u);  // every ref, the last one included
      // top_k 10 > 8 refs: all 8 refs ranked, in the reference order.
      EXPECT_EQ(ids(qm), rankByGrey(c.queries[q], c.refs, 8));
      for (const auto& m : qm.best) {
        EXPECT_NEAR(m.error, levels(std::abs(c.queries[q] - c.refs[m.id])), tolerance(path));
      }
    }
    // Q1's only true match is the last ref R7, an exact copy: rank 1 at 0.
    ASSERT_FALSE(r.matches[1].best.empty());
    EXPECT_EQ(r.matches[1].best[0].id, 7u);
    EXPECT_NEAR(r.matches[1].best[0].error, 0.0, tolerance(path));
    // The distance matrix: 8 queries x 8 refs, every cell computed.
    ASSERT_EQ(r.distances.rows, 8);
    ASSERT_EQ(r.distances.cols, 8);
    for (int q = 0; q < 8; ++q) {
      for (int f = 0; f < 8; ++f) {
        EXPECT_NEAR(r.distances(q, f), levels(std::abs(c.queries[q] - c.refs[f])), 1e-6)
            << q << "," << f;
      }
    }
  }
}

TEST(RunBenchmark, TwoTraversalsMetricsEqualTheHandCount) {
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    SCOPED_TRACE(matching::toString(path));
    TwoTraversals c;
    const BenchmarkResult res = runBenchmark({profileSpec()}, c.posing(), optionsFor(path));
    const RetrievalMetrics& m = res.runs[0].retrieval;
    EXPECT_EQ(m.queries, 8u);
    EXPECT_EQ(m.queries_with_gt, 7u);  // all but Q3
    // Best distances ascending, cumulative (TP, FP): 0 Q0 Q1 (2,0); 1 Q6 (2,1);
    // 2 Q2 (2,2); 5 Q5 (3,2); 12 Q7 (4,2); 14 Q3 (4,3); 30 Q4 (4,4). Recall of 7.
    const std::vector<PrPoint> want = {{levels(0), 1.0, 2.0 / 7},
                                       {levels(1), 2.0 / 3, 2.0 / 7},
                                       {levels(2), 0.5, 2.0 / 7},
                                       {levels(5), 0.6, 3.0 / 7},
                                       {levels(12), 2.0 / 3, 4.0 / 7},
                                       {levels(14), 4.0 / 7, 4.0 / 7},
                                       {levels(30), 0.5, 4.0 / 7}};
    ASSERT_EQ(m.curve.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_NEAR(m.curve[i].threshold, want[i].threshold, tolerance(path)) << i;
      EXPECT_DOUBLE_EQ(m.curve[i].precision, want[i].precision) << i;
      EXPECT_DOUBLE_EQ(m.curve[i].recall, want[i].recall) << i;
    }
    // Trapezoids from (0, 1): 2/7 * 1 + 1/7 * (1/2 + 3/5) / 2 + 1/7 * (3/5 + 2/3) / 2 = 191/420.
    EXPECT_NEAR(m.auc, 191.0 / 420, 1e-12);
    EXPECT_DOUBLE_EQ(m.r_at_100p, 2.0 / 7);
    EXPECT_DOUBLE_EQ(m.recall_at_1, 4.0 / 7);  // Q0 Q1 Q5 Q7
    EXPECT_DOUBLE_EQ(m.recall_at_5, 5.0 / 7);  // and Q2 (rank 2)
    EXPECT_DOUBLE_EQ(m.recall_at_10, 1.0);     // and Q4, Q6 (rank 7)
    EXPECT_NEAR(m.max_f1, 8.0 / 13, 1e-12);    // at (2/3, 4/7): 2 * 8/21 / (26/21)
    EXPECT_DOUBLE_EQ(m.threshold, 0.025);      // the descriptor's vt_match_threshold
    // Best distances <= 6.375 levels: 0 0 1 2 5 -> TP 3 (Q0 Q1 Q5), FP 2 (Q6 Q2).
    EXPECT_DOUBLE_EQ(m.precision_at_threshold, 0.6);
    EXPECT_DOUBLE_EQ(m.recall_at_threshold, 3.0 / 7);

    // Learning over the 16 frames refs then queries (ground truth (8 + q, r)),
    // min gap 2. Refs are 30 levels apart: 8 new templates T0..T7.
    //   f8  (Q0) T0 at 0: claim, (8,0) is T0's -> TP
    //   f9  (Q1) T7 at 0: created at 7, 9 - 7 = 2 <= gap: no claim; (9,7) is within
    //            the gap, not expected
    //   f10 (Q2) T2 at 2: claim, (10,3) is T3's -> FP
    //   f11 (Q3) new T8 (T1 at 14 > 6.375)
    //   f12 (Q4) new T9, (12,1) expected -> FN
    //   f13 (Q5) T4 at 5: claim, (13,4) -> TP
    //   f14 (Q6) T3 at 1: claim, (14,0) is T0's -> FP
    //   f15 (Q7) new T10 (T5 at 12), (15,5) expected -> FN
    const LearningMetrics& l = res.runs[0].learning;
    EXPECT_EQ(l.expected, 6u);  // f8 f10 f12 f13 f14 f15
    EXPECT_EQ(l.tp, 2u);
    EXPECT_EQ(l.fp, 2u);
    EXPECT_EQ(l.fn, 4u);  // f10 f12 f14 f15
    EXPECT_DOUBLE_EQ(l.precision, 0.5);
    EXPECT_DOUBLE_EQ(l.recall, 1.0 / 3);
    EXPECT_EQ(l.templates, 11u);
    const std::vector<uint32_t> want_ids = {0, 1, 2, 3, 4, 5, 6, 7, 0, 7, 2, 8, 9, 4, 3, 10};
    ASSERT_EQ(res.runs[0].events.size(), 16u);
    for (uint32_t f = 0; f < 16; ++f) {
      const auto& e = res.runs[0].events[f];
      EXPECT_EQ(e.frame, f);
      EXPECT_EQ(e.template_id, want_ids[f]) << f;
      EXPECT_EQ(e.is_new, f < 8 || f == 11 || f == 12 || f == 15) << f;
    }
    EXPECT_EQ(res.runs[0].blank_frames, 0u);
    EXPECT_TRUE(res.bad_frames.empty());
  }
}

TEST(RunBenchmark, TheStoreKeepsKMatchesBesidesTheSoftOnes) {
  // (2, 2) soft only: Q2's nearest R2 is set aside, its hard R3 (rank 2)
  // becomes its best. With --k 1 the store is asked for 1 + 1 matches.
  TwoTraversals c;
  c.gt.add(2, 2, false);
  BenchmarkOptions o = optionsFor(StorePath::kExact);
  o.top_k = 1;
  const BenchmarkResult res = runBenchmark({profileSpec()}, c.posing(), o);
  const DescriptorResult& r = res.runs[0];
  EXPECT_EQ(ids(r.matches[2]), (std::vector<uint32_t>{2, 3}));
  EXPECT_EQ(r.matches[0].best.size(), 2u);
  EXPECT_EQ(r.retrieval.soft_matches, 1u);
  EXPECT_DOUBLE_EQ(r.retrieval.recall_at_1, 5.0 / 7);  // Q0 Q1 Q2 Q5 Q7
  EXPECT_TRUE(std::isnan(r.retrieval.recall_at_5));  // one rank kept
}

TEST(RunBenchmark, ReferenceRevisitsScoreTheReferenceTraversalsClaims) {
  // Refs R0..R7 as one sequence of their own: with no revisits given, their
  // claims (if any) are reference claims; given revisits make them scored.
  TwoTraversals c;
  DescriptorSpec loose = profileSpec("loose", 1.0);  // every frame matches the first template
  const BenchmarkResult apart = runBenchmark({loose}, c.posing(), optionsFor(StorePath::kExact));
  const LearningMetrics& a = apart.runs[0].learning;
  EXPECT_EQ(a.reference_claims, 5u);  // R3..R7 on R0's template, beyond the gap of 2
  datasets::GroundTruth revisits(8, 8);
  revisits.add(7, 0);  // a made-up revisit: R7's claim on R0's template becomes true
  Posing p = c.posing();
  p.ref_revisits = &revisits;
  const BenchmarkResult scored = runBenchmark({loose}, p, optionsFor(StorePath::kExact));
  const LearningMetrics& b = scored.runs[0].learning;
  EXPECT_EQ(b.reference_claims, 0u);
  EXPECT_EQ(b.tp + b.fp + b.soft_claims, a.tp + a.fp + a.soft_claims + a.reference_claims);
  EXPECT_EQ(b.tp, a.tp + 1);
  EXPECT_EQ(b.expected, a.expected + 1);
}

TEST(RunBenchmark, DistanceMatrixIsKeptUpToMaxMatrixFramesQueriesAndRefs) {
  // 8 queries x 8 refs: kept with a limit of 8, dropped with 7; the matches
  // are the same either way.
  TwoTraversals c;
  BenchmarkOptions o = optionsFor(StorePath::kExact);
  o.max_matrix_frames = 8;
  const BenchmarkResult kept = runBenchmark({profileSpec()}, c.posing(), o);
  EXPECT_EQ(kept.runs[0].distances.rows, 8);
  EXPECT_EQ(kept.runs[0].distances.cols, 8);
  o.max_matrix_frames = 7;
  const BenchmarkResult dropped = runBenchmark({profileSpec()}, c.posing(), o);
  EXPECT_TRUE(dropped.runs[0].distances.empty());
  ASSERT_EQ(dropped.runs[0].matches.size(), 8u);
  for (size_t q = 0; q < 8; ++q)
    EXPECT_EQ(ids(dropped.runs[0].matches[q]), ids(kept.runs[0].matches[q])) << q;
}

// One sequence (grey levels), min gap 2: frame t is compared with r < t - 2.
//   f0 10  f1 60  f2 153  f3 150  f4 152  f5 150  f6 62  f7 225
// Frame 5 is an exact copy of frame 3 (= t - g, not eligible) and 3 levels
// from frame 2 (= t - g - 1, eligible); frame 4 (2 levels) is not eligible.
// Ground truth: (3,1) lies exactly at the gap (t - r = 2), so it is never
// reachable; (4,0) (5,2) (6,1) (7,3) are.
struct OneSequence {
  const std::vector<int> greys = {10, 60, 153, 150, 152, 150, 62, 225};
  MemorySequence seq{flats(greys)};
  GroundTruth gt{8, 8};
  OneSequence() {
    for (auto [q, r] :
         std::vector<std::pair<uint32_t, uint32_t>>{{3, 1}, {4, 0}, {5, 2}, {6, 1}, {7, 3}}) {
      gt.add(q, r);
    }
  }
  Posing posing(size_t gap = 2) { return Posing{&seq, nullptr, &gt, gap}; }
};

TEST(RunBenchmark, OneSequenceFrameTMatchesOnlyFramesBeforeTMinusGap) {
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    SCOPED_TRACE(matching::toString(path));
    OneSequence c;
    const BenchmarkResult res = runBenchmark({profileSpec()}, c.posing(), optionsFor(path));
    EXPECT_EQ(res.num_refs, 8u);
    EXPECT_EQ(res.num_queries, 8u);
    const DescriptorResult& r = res.runs[0];
    ASSERT_EQ(r.matches.size(), 8u);
    for (uint32_t t = 0; t < 8; ++t) {
      SCOPED_TRACE("frame " + std::to_string(t));
      const uint32_t end = t > 2 ? t - 2 : 0;  // frames r < t - 2
      EXPECT_EQ(r.matches[t].query, t);
      EXPECT_EQ(r.matches[t].ref_end, end);
      EXPECT_EQ(ids(r.matches[t]), rankByGrey(c.greys[t], c.greys, end));
      // Row t of the matrix: computed exactly where r < t - 2, NaN elsewhere.
      for (int f = 0; f < 8; ++f) {
        if (static_cast<uint32_t>(f) < end) {
          EXPECT_NEAR(
              r.distances(static_cast<int>(t), f), levels(std::abs(c.greys[t] - c.greys[f])), 1e-6)
              << f;
        } else {
          EXPECT_TRUE(std::isnan(r.distances(static_cast<int>(t), f))) << f;
        }
      }
    }
    // The boundary of frame 5: frame 2 = t - g - 1 is its best (3 levels),
    // its copy frame 3 = t - g (0 levels) and frame 4 (2 levels) are out.
    ASSERT_FALSE(r.matches[5].best.empty());
    EXPECT_EQ(r.matches[5].best[0].id, 2u);
    EXPECT_NEAR(r.matches[5].best[0].error, levels(3), tolerance(path));
    EXPECT_EQ(r.matches[5].ref_end, 3u);
    // Frame g + 1 = 3 is the first with a candidate: frame 0 alone.
    EXPECT_EQ(ids(r.matches[3]), std::vector<uint32_t>{0});
    EXPECT_TRUE(r.matches[2].best.empty());

    // With gap 0 frame 5 may match every earlier frame and finds its copy.
    const BenchmarkResult g0 = runBenchmark({profileSpec()}, c.posing(0), optionsFor(path));
    EXPECT_EQ(g0.runs[0].matches[5].ref_end, 5u);
    EXPECT_EQ(g0.runs[0].matches[5].best[0].id, 3u);
    EXPECT_EQ(ids(g0.runs[0].matches[1]), std::vector<uint32_t>{0});
  }
}

TEST(RunBenchmark, OneSequenceMetricsEqualTheHandCount) {
  OneSequence c;
  const BenchmarkResult res =
      runBenchmark({profileSpec()}, c.posing(), optionsFor(StorePath::kExact));
  // Best matches: f3 f0 @140 (false: (3,1) is out of reach), f4 f1 @92 (false,
  // its true f0 is rank 2), f5 f2 @3 (true), f6 f1 @2 (true), f7 f2 @72 (false,
  // its true f3 @75 is rank 3 after f4 @73).
  const RetrievalMetrics& m = res.runs[0].retrieval;
  EXPECT_EQ(m.queries, 5u);          // f3..f7; f0..f2 have no candidate
  EXPECT_EQ(m.queries_with_gt, 4u);  // f4..f7; not f3
  // Ascending: 2 T, 3 T, 72 F, 92 F, 140 F (recall of 4).
  const std::vector<PrPoint> want = {{levels(2), 1.0, 0.25},
                                     {levels(3), 1.0, 0.5},
                                     {levels(72), 2.0 / 3, 0.5},
                                     {levels(92), 0.5, 0.5},
                                     {levels(140), 0.4, 0.5}};
  ASSERT_EQ(m.curve.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(m.curve[i].threshold, want[i].threshold, 1e-12) << i;
    EXPECT_DOUBLE_EQ(m.curve[i].precision, want[i].precision) << i;
    EXPECT_DOUBLE_EQ(m.curve[i].recall, want[i].recall) << i;
  }
  EXPECT_NEAR(m.auc, 0.5, 1e-12);  // 0.5 * 1, then flat
  EXPECT_DOUBLE_EQ(m.r_at_100p, 0.5);
  EXPECT_DOUBLE_EQ(m.recall_at_1, 0.5);
  EXPECT_DOUBLE_EQ(m.recall_at_5, 1.0);
  EXPECT_NEAR(m.max_f1, 2.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(m.precision_at_threshold, 1.0);  // 2 and 3 levels <= 6.375
  EXPECT_DOUBLE_EQ(m.recall_at_threshold, 0.5);

  // Learning, gap 2: f0 T0, f1 T1, f2 T2 new; f3 T2 (3 - 2 = 1 <= gap: no
  // claim), f4 T2 (4 - 2 = 2 <= gap: no claim, (4,0) expected -> FN), f5 T2
  // (5 - 2 = 3 > gap: claim, (5,2) -> TP), f6 T1 (claim, (6,1) -> TP), f7 new T3
  // ((7,3) expected -> FN). (3,1) is at the gap: f3 is not expected.
  const LearningMetrics& l = res.runs[0].learning;
  EXPECT_EQ(l.expected, 4u);
  EXPECT_EQ(l.tp, 2u);
  EXPECT_EQ(l.fp, 0u);
  EXPECT_EQ(l.fn, 2u);
  EXPECT_DOUBLE_EQ(l.precision, 1.0);
  EXPECT_DOUBLE_EQ(l.recall, 0.5);
  EXPECT_EQ(l.templates, 4u);
  const std::vector<uint32_t> want_ids = {0, 1, 2, 2, 2, 2, 1, 3};
  ASSERT_EQ(res.runs[0].events.size(), 8u);
  for (uint32_t f = 0; f < 8; ++f) {
    EXPECT_EQ(res.runs[0].events[f].template_id, want_ids[f]) << f;
    EXPECT_EQ(res.runs[0].events[f].is_new, f < 3 || f == 7) << f;
  }
}

// 64x48 frames for gabor_grid: stripes of 4 px (textured) or uniform (blank:
// every complex cell 0, below blank_threshold).
cv::Mat stripes(bool vertical) {
  cv::Mat1b m(48, 64);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) m(y, x) = (((vertical ? x : y) / 4) % 2) ? 230 : 20;
  return m;
}
cv::Mat uniform(int grey) { return cv::Mat1b(48, 64, static_cast<uint8_t>(grey)); }

TEST(RunBenchmark, BlankQueriesClaimNothingAndAreCounted) {
  DescriptorSpec gabor;
  gabor.label = "gabor";
  gabor.descriptor = "gabor_grid";
  // Precondition: the descriptor calls uniform frames blank and stripes not.
  const auto d = descriptors::Descriptor::create("gabor_grid", Json::object());
  ASSERT_TRUE(d->isBlank(d->compute(uniform(128))));
  ASSERT_FALSE(d->isBlank(d->compute(stripes(true))));
  ASSERT_FALSE(d->isBlank(d->compute(stripes(false))));

  // Gap 1. f0 A, f1 blank, f2 B, f3 blank, f4 A again, f5 blank.
  // Ground truth (3,1) (4,0) (5,1): the blank f3 and f5 have reachable pairs.
  MemorySequence seq(
      {stripes(true), uniform(128), stripes(false), uniform(0), stripes(true), uniform(200)});
  GroundTruth gt(6, 6);
  gt.add(3, 1);
  gt.add(4, 0);
  gt.add(5, 1);
  const BenchmarkResult res =
      runBenchmark({gabor}, Posing{&seq, nullptr, &gt, 1}, optionsFor(StorePath::kExact));
  const DescriptorResult& r = res.runs[0];
  EXPECT_EQ(r.blank_frames, 3u);
  ASSERT_EQ(r.matches.size(), 6u);
  for (uint32_t t : {1u, 3u, 5u}) {
    // f3 and f5 have eligible frames, blank f1 among them at distance 0, yet
    // a blank query gets no candidate at all.
    EXPECT_EQ(r.matches[t].ref_end, t - 1) << t;
    EXPECT_TRUE(r.matches[t].best.empty()) << t;
    for (int f = 0; f < 6; ++f)
      EXPECT_TRUE(std::isnan(r.distances(static_cast<int>(t), f))) << t << "," << f;
  }
  EXPECT_EQ(ids(r.matches[2]), std::vector<uint32_t>{0});
  ASSERT_FALSE(r.matches[4].best.empty());
  EXPECT_EQ(r.matches[4].best[0].id, 0u);
  EXPECT_EQ(r.matches[4].best[0].error, 0.0);  // identical frames
  // Retrieval: candidates for f2 and f4 only; f3 f4 f5 have reachable pairs,
  // and only f4 finds its pair.
  EXPECT_EQ(r.retrieval.queries, 2u);
  EXPECT_EQ(r.retrieval.queries_with_gt, 3u);
  EXPECT_DOUBLE_EQ(r.retrieval.recall_at_1, 1.0 / 3);
  // Learning: blank frames go to the reserved template and claim nothing;
  // f3 and f5 are expected and missed, f4 matches A (created at 0): TP.
  ASSERT_EQ(r.events.size(), 6u);
  for (uint32_t t : {1u, 3u, 5u}) EXPECT_TRUE(r.events[t].blank()) << t;
  EXPECT_EQ(r.events[4].template_id, r.events[0].template_id);
  EXPECT_FALSE(r.events[4].is_new);
  EXPECT_TRUE(r.events[2].is_new);  // B is a template of its own
  EXPECT_EQ(r.learning.templates, 2u);
  EXPECT_EQ(r.learning.expected, 3u);
  EXPECT_EQ(r.learning.tp, 1u);
  EXPECT_EQ(r.learning.fp, 0u);
  EXPECT_EQ(r.learning.fn, 2u);
}

TEST(RunBenchmark, SkippedBadFramesAreListedAndMatchesNameFrameNumbers) {
  // One sequence, gap 1, frame 1 undecodable: store entries are frames 0 2 3
  // 4 5 at store positions 0 1 2 3 4, so every later frame sits one position
  // below its number.
  //   f4 (102) may match frames < 3: f0, f2 -> f2 at 2 levels (store position 1)
  //   f5 (198) may match frames < 4: f0, f2, f3 -> f3 at 2 levels (store position 2)
  MemorySequence seq(flats({10, 0, 100, 200, 102, 198}), {{1, ErrorKind::kInput}});
  GroundTruth gt(6, 6);
  gt.add(4, 2);
  gt.add(5, 3);
  BenchmarkOptions o = optionsFor(StorePath::kExact);
  o.skip_bad_frames = true;
  const BenchmarkResult res = runBenchmark({profileSpec()}, Posing{&seq, nullptr, &gt, 1}, o);
  ASSERT_EQ(res.bad_frames.size(), 1u);
  EXPECT_EQ(res.bad_frames[0].frame, 1u);
  EXPECT_EQ(res.bad_frames[0].message, "mem1: cannot decode image");
  const DescriptorResult& r = res.runs[0];
  ASSERT_EQ(r.matches.size(), 5u);  // no entry for the bad frame
  const std::vector<uint32_t> queries = {0, 2, 3, 4, 5};
  for (size_t i = 0; i < queries.size(); ++i) EXPECT_EQ(r.matches[i].query, queries[i]);
  EXPECT_EQ(ids(r.matches[1]), std::vector<uint32_t>{0});          // f2: frames < 1
  EXPECT_EQ(ids(r.matches[2]), std::vector<uint32_t>{0});          // f3: frames < 2, f1 bad
  EXPECT_EQ(ids(r.matches[3]), (std::vector<uint32_t>{2, 0}));     // f4
  EXPECT_EQ(ids(r.matches[4]), (std::vector<uint32_t>{3, 2, 0}));  // f5: 2, 98, 188 levels
  EXPECT_EQ(r.matches[4].ref_end, 4u);
  EXPECT_DOUBLE_EQ(r.retrieval.recall_at_1, 1.0);  // (4,2) and (5,3) at rank 1
  // Matrix columns and rows are frame numbers: the bad frame's are NaN.
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(std::isnan(r.distances(1, i)));
    EXPECT_TRUE(std::isnan(r.distances(i, 1)));
  }
  EXPECT_NEAR(r.distances(4, 2), levels(2), 1e-6);
  EXPECT_NEAR(r.distances(5, 3), levels(2), 1e-6);
  // Learning sees frame numbers too, without the bad one.
  std::vector<uint32_t> frames;
  for (const auto& e : r.events) frames.push_back(e.frame);
  EXPECT_EQ(frames, (std::vector<uint32_t>{0, 2, 3, 4, 5}));

  // Two traversals: refs {10, bad, 100}, queries {bad, 100, 12}. A bad query
  // is listed as refs + its index (3); query 1 finds ref 2 at store position 1.
  MemorySequence ref(flats({10, 0, 100}), {{1, ErrorKind::kInput}});
  MemorySequence query(flats({0, 100, 12}), {{0, ErrorKind::kInput}});
  GroundTruth gt2(3, 3);
  gt2.add(1, 2);
  gt2.add(2, 0);
  const BenchmarkResult two = runBenchmark({profileSpec()}, Posing{&ref, &query, &gt2, 1}, o);
  ASSERT_EQ(two.bad_frames.size(), 2u);
  EXPECT_EQ(two.bad_frames[0].frame, 1u);
  EXPECT_EQ(two.bad_frames[1].frame, 3u);
  ASSERT_EQ(two.runs[0].matches.size(), 2u);
  EXPECT_EQ(two.runs[0].matches[0].query, 1u);
  EXPECT_EQ(two.runs[0].matches[0].ref_end, 3u);
  EXPECT_EQ(ids(two.runs[0].matches[0]), (std::vector<uint32_t>{2, 0}));
  EXPECT_EQ(ids(two.runs[0].matches[1]), (std::vector<uint32_t>{0, 2}));
  EXPECT_DOUBLE_EQ(two.runs[0].retrieval.recall_at_1, 1.0);
}

// The kind of error runBenchmark throws, 0 for none.
int errorKind(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.what();
    return static_cast<int>(e.kind());
  }
  return 0;
}

TEST(RunBenchmark, BadFramesFailUnlessSkippedAndOnlyInputErrorsAreSkipped) {
  GroundTruth gt(4, 4);
  gt.add(3, 0);
  const Posing dummy{nullptr, nullptr, &gt, 1};
  auto runWith = [&](std::map<size_t, ErrorKind> bad, bool skip) {
    return [bad, skip, &gt] {
      MemorySequence seq(flats({10, 20, 30, 12}), bad);
      BenchmarkOptions o;
      o.skip_bad_frames = skip;
      runBenchmark({profileSpec()}, Posing{&seq, nullptr, &gt, 1}, o);
    };
  };
  std::string message;
  EXPECT_EQ(errorKind(runWith({{2, ErrorKind::kInput}}, false), &message),
            static_cast<int>(ErrorKind::kInput));
  EXPECT_EQ(message, "mem2: cannot decode image");
  EXPECT_EQ(errorKind(runWith({{2, ErrorKind::kInput}}, true)), 0);
  // Only undecodable input is skipped; other errors still end the run.
  EXPECT_EQ(errorKind(runWith({{2, ErrorKind::kOutput}}, true)),
            static_cast<int>(ErrorKind::kOutput));
  EXPECT_EQ(errorKind(runWith({{2, ErrorKind::kConfig}}, true)),
            static_cast<int>(ErrorKind::kConfig));
  // Nothing decodable is an input error even when skipping.
  EXPECT_EQ(errorKind(runWith({{0, ErrorKind::kInput},
                               {1, ErrorKind::kInput},
                               {2, ErrorKind::kInput},
                               {3, ErrorKind::kInput}},
                              true),
                      &message),
            static_cast<int>(ErrorKind::kInput));
  EXPECT_EQ(message, "memory: no frame could be decoded");
  EXPECT_EQ(errorKind([&] { runBenchmark({profileSpec()}, dummy, {}); }),
            static_cast<int>(ErrorKind::kConfig));
}

TEST(RunBenchmark, AFrameOfAnotherSizeIsAnInputErrorNamingIt) {
  std::vector<cv::Mat> frames = flats({10, 20, 30, 40});
  frames[2] = cv::Mat1b(5, 8, uint8_t{30});
  MemorySequence seq(frames);
  GroundTruth gt(4, 4);
  gt.add(3, 0);
  std::string message;
  EXPECT_EQ(errorKind(
                [&] {
                  runBenchmark({profileSpec()}, Posing{&seq, nullptr, &gt, 1}, {});
                },
                &message),
            static_cast<int>(ErrorKind::kInput));
  EXPECT_EQ(message, "mem2: image is 8x5, the first frame is 8x4");
}

TEST(RunBenchmark, OptionalDescriptorThatDoesNotFitIsSkippedAnExplicitOneFails) {
  TwoTraversals c;
  DescriptorSpec wide = profileSpec("too wide");
  wide.options["template_x_size"] = 9;  // the frames are 8 pixels wide
  wide.optional = true;
  const BenchmarkResult res =
      runBenchmark({wide, profileSpec()}, c.posing(), optionsFor(StorePath::kExact));
  ASSERT_EQ(res.runs.size(), 2u);
  EXPECT_NE(res.runs[0].skipped.find("template_x_size"), std::string::npos) << res.runs[0].skipped;
  EXPECT_TRUE(res.runs[0].matches.empty());
  EXPECT_TRUE(res.runs[0].events.empty());
  EXPECT_TRUE(res.runs[1].skipped.empty());
  EXPECT_DOUBLE_EQ(res.runs[1].retrieval.recall_at_1, 4.0 / 7);  // the other run is unaffected
  wide.optional = false;
  EXPECT_EQ(errorKind([&] { runBenchmark({wide}, c.posing(), {}); }),
            static_cast<int>(ErrorKind::kConfig));
}

// Every number of the retrieval metrics, the curve included.
std::vector<double> retrievalNumbers(const RetrievalMetrics& m) {
  std::vector<double> v = {m.auc,
                           m.r_at_100p,
                           m.recall_at_1,
                           m.recall_at_5,
                           m.recall_at_10,
                           m.max_f1,
                           m.threshold,
                           m.precision_at_threshold,
                           m.recall_at_threshold,
                           static_cast<double>(m.queries),
                           static_cast<double>(m.queries_with_gt)};
  for (const PrPoint& p : m.curve) v.insert(v.end(), {p.threshold, p.precision, p.recall});
  return v;
}

void expectSameResults(const BenchmarkResult& a, const BenchmarkResult& b) {
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (size_t i = 0; i < a.runs.size(); ++i) {
    SCOPED_TRACE(a.runs[i].spec.label);
    const DescriptorResult& x = a.runs[i];
    const DescriptorResult& y = b.runs[i];
    ASSERT_EQ(x.matches.size(), y.matches.size());
    for (size_t q = 0; q < x.matches.size(); ++q) {
      EXPECT_EQ(x.matches[q].query, y.matches[q].query);
      EXPECT_EQ(x.matches[q].ref_end, y.matches[q].ref_end);
      ASSERT_EQ(x.matches[q].best.size(), y.matches[q].best.size());
      for (size_t k = 0; k < x.matches[q].best.size(); ++k) {
        EXPECT_EQ(x.matches[q].best[k].id, y.matches[q].best[k].id);
        EXPECT_EQ(x.matches[q].best[k].error, y.matches[q].best[k].error);
      }
    }
    ASSERT_EQ(x.events.size(), y.events.size());
    for (size_t f = 0; f < x.events.size(); ++f) {
      EXPECT_EQ(x.events[f].frame, y.events[f].frame);
      EXPECT_EQ(x.events[f].template_id, y.events[f].template_id);
      EXPECT_EQ(x.events[f].is_new, y.events[f].is_new);
      EXPECT_EQ(x.events[f].error, y.events[f].error);
    }
    EXPECT_EQ(retrievalNumbers(x.retrieval), retrievalNumbers(y.retrieval));
    EXPECT_EQ(x.learning.expected, y.learning.expected);
    EXPECT_EQ(x.learning.tp, y.learning.tp);
    EXPECT_EQ(x.learning.fp, y.learning.fp);
    EXPECT_EQ(x.learning.templates, y.learning.templates);
    EXPECT_EQ(x.blank_frames, y.blank_frames);
    ASSERT_EQ(x.distances.size(), y.distances.size());
    for (int r = 0; r < x.distances.rows; ++r) {
      for (int f = 0; f < x.distances.cols; ++f) {
        const float u = x.distances(r, f), v = y.distances(r, f);
        EXPECT_TRUE((std::isnan(u) && std::isnan(v)) || u == v) << r << "," << f;
      }
    }
  }
}

TEST(RunBenchmark, ThreadCountChangesNothing) {
  // Three runs (six tasks): the profile, a looser threshold, and gabor_grid
  // (every flat frame blank).
  DescriptorSpec gabor;
  gabor.label = "gabor";
  gabor.descriptor = "gabor_grid";
  const std::vector<DescriptorSpec> specs = {profileSpec(), profileSpec("loose", 0.1), gabor};
  TwoTraversals c;
  const BenchmarkResult one = runBenchmark(specs, c.posing(), optionsFor(StorePath::kFast, 1));
  EXPECT_EQ(one.runs[2].blank_frames, 16u);
  EXPECT_NE(one.runs[0].learning.templates, one.runs[1].learning.templates);  // the runs differ
  for (size_t threads : {2u, 3u, 8u}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    TwoTraversals d;
    expectSameResults(one, runBenchmark(specs, d.posing(), optionsFor(StorePath::kFast, threads)));
  }
  OneSequence s, t;
  expectSameResults(runBenchmark(specs, s.posing(), optionsFor(StorePath::kExact, 1)),
                    runBenchmark(specs, t.posing(), optionsFor(StorePath::kExact, 3)));
}

TEST(RunBenchmark, RunsThatShareValuesOrRetrievalGetWhatEachGetsAlone) {
  // loose: only the threshold differs from profile (its values and its
  // retrieval are profile's); shifted: a matching key (values shared,
  // retrieval its own); narrow: a descriptor option (nothing shared); the
  // second gabor: only blank_threshold (values shared).
  DescriptorSpec shifted = profileSpec("shifted"), narrow = profileSpec("narrow");
  shifted.options["vt_shift_match"] = 1;
  narrow.options["template_x_size"] = 2;
  DescriptorSpec gabor, gabor_blank;
  gabor.label = "gabor";
  gabor.descriptor = gabor_blank.descriptor = "gabor_grid";
  gabor_blank.label = "gabor_blank";
  gabor_blank.options = {{"blank_threshold", 0.0}};  // never blank
  const std::vector<DescriptorSpec> specs = {profileSpec(), profileSpec("loose", 0.1), shifted, narrow, gabor,
                                             gabor_blank};
  for (bool two : {true, false}) {
    SCOPED_TRACE(two ? "two traversals" : "one sequence");
    TwoTraversals c;
    OneSequence o;
    // run_done reports each run once, complete: as the result holds it.
    BenchmarkOptions with_done = optionsFor(StorePath::kFast, 2);
    std::vector<int> calls(specs.size(), 0);
    std::vector<DescriptorResult> reported(specs.size());
    with_done.run_done = [&](size_t i, const DescriptorResult& r) {
      ++calls[i];
      reported[i] = r;
    };
    const BenchmarkResult all = runBenchmark(specs, two ? c.posing() : o.posing(), with_done);
    EXPECT_EQ(calls, std::vector<int>(specs.size(), 1));
    for (size_t i = 0; i < specs.size(); ++i) {
      BenchmarkResult a, b;
      a.runs = {reported[i]};
      b.runs = {all.runs[i]};
      expectSameResults(a, b);
    }
    for (size_t i = 0; i < specs.size(); ++i) {
      TwoTraversals d;
      OneSequence p;
      BenchmarkResult alone = runBenchmark({specs[i]}, two ? d.posing() : p.posing(), optionsFor(StorePath::kFast));
      BenchmarkResult one_of_all;
      one_of_all.runs = {all.runs[i]};
      expectSameResults(alone, one_of_all);
    }
    // The sharing took place: shared work reports one and the same time.
    const auto& r = all.runs;
    EXPECT_EQ(r[1].timings.describe_ms_per_frame, r[0].timings.describe_ms_per_frame);
    EXPECT_EQ(r[2].timings.describe_ms_per_frame, r[0].timings.describe_ms_per_frame);
    EXPECT_EQ(r[5].timings.describe_ms_per_frame, r[4].timings.describe_ms_per_frame);
    EXPECT_EQ(r[1].timings.retrieval_ms_per_query, r[0].timings.retrieval_ms_per_query);
    if (two) {
      EXPECT_NE(r[1].learning.templates, r[0].learning.templates);  // the thresholds differ
    }
    EXPECT_EQ(r[4].blank_frames, two ? 16u : 8u);  // each gabor run by its own blank_threshold
    EXPECT_EQ(r[5].blank_frames, 0u);
  }
}

std::set<std::string> keysOf(const Json& j) {
  std::set<std::string> out;
  for (auto it = j.begin(); it != j.end(); ++it) out.insert(it.key());
  return out;
}

// A JSON array of numbers, null as NaN.
std::vector<double> numbersOf(const Json& j) {
  std::vector<double> out;
  for (const Json& v : j) out.push_back(v.is_null() ? std::nan("") : v.get<double>());
  return out;
}

// Equal element by element, NaN equal to NaN.
void expectSameNumbers(const std::vector<double>& got, const std::vector<double>& want, const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(want[i])) {
      EXPECT_TRUE(std::isnan(got[i])) << what << " " << i;
    } else {
      EXPECT_EQ(got[i], want[i]) << what << " " << i;
    }
  }
}

// Every field of the "retrieval" and "learning" objects against the
// DescriptorResult; the key sets are fixed, so a new field cannot go unchecked.
void expectJsonEqualsMetrics(const Json& run, const DescriptorResult& r) {
  const Json& jr = run.at("retrieval");
  const RetrievalMetrics& m = r.retrieval;
  EXPECT_EQ(keysOf(jr),
            (std::set<std::string>{"auc",
                                   "r_at_100p",
                                   "recall_at_1",
                                   "recall_at_5",
                                   "recall_at_10",
                                   "recall_at_n",
                                   "precision_at_n",
                                   "extended_precision",
                                   "max_f1",
                                   "threshold",
                                   "precision_at_threshold",
                                   "recall_at_threshold",
                                   "queries",
                                   "queries_with_gt",
                                   "soft_matches",
                                   "chance"}));
  EXPECT_EQ(jr.at("auc").get<double>(), m.auc);
  EXPECT_EQ(jr.at("r_at_100p").get<double>(), m.r_at_100p);
  EXPECT_EQ(jr.at("recall_at_1").get<double>(), m.recall_at_1);
  EXPECT_EQ(jr.at("recall_at_5").get<double>(), m.recall_at_5);
  EXPECT_EQ(jr.at("recall_at_10").get<double>(), m.recall_at_10);
  expectSameNumbers(numbersOf(jr.at("recall_at_n")), m.recall_at_n, "recall_at_n");
  expectSameNumbers(numbersOf(jr.at("precision_at_n")), m.precision_at_n, "precision_at_n");
  EXPECT_EQ(jr.at("extended_precision").get<double>(), m.extended_precision);
  EXPECT_EQ(jr.at("max_f1").get<double>(), m.max_f1);
  EXPECT_EQ(jr.at("threshold").get<double>(), m.threshold);
  EXPECT_EQ(jr.at("precision_at_threshold").get<double>(), m.precision_at_threshold);
  EXPECT_EQ(jr.at("recall_at_threshold").get<double>(), m.recall_at_threshold);
  EXPECT_EQ(jr.at("queries").get<size_t>(), m.queries);
  EXPECT_EQ(jr.at("queries_with_gt").get<size_t>(), m.queries_with_gt);
  EXPECT_EQ(jr.at("soft_matches").get<size_t>(), m.soft_matches);
  EXPECT_EQ(run.at("queries").get<size_t>(), m.queries_with_gt);
  const Json& jc = jr.at("chance");
  EXPECT_EQ(keysOf(jc), (std::set<std::string>{"auc", "r_at_100p", "max_f1", "extended_precision", "recall_at_1",
                                               "recall_at_5", "recall_at_10", "recall_at_n", "precision_at_n"}));
  EXPECT_EQ(jc.at("auc").get<double>(), m.chance.auc);
  EXPECT_EQ(jc.at("r_at_100p").get<double>(), m.chance.r_at_100p);
  EXPECT_EQ(jc.at("max_f1").get<double>(), m.chance.max_f1);
  EXPECT_EQ(jc.at("extended_precision").get<double>(), m.chance.extended_precision);
  EXPECT_EQ(jc.at("recall_at_1").get<double>(), m.chance.recall_at_1);
  EXPECT_EQ(jc.at("recall_at_5").get<double>(), m.chance.recall_at_5);
  EXPECT_EQ(jc.at("recall_at_10").get<double>(), m.chance.recall_at_10);
  expectSameNumbers(numbersOf(jc.at("recall_at_n")), m.chance.recall_at_n, "chance recall_at_n");
  expectSameNumbers(numbersOf(jc.at("precision_at_n")), m.chance.precision_at_n, "chance precision_at_n");
  const Json& jl = run.at("learning");
  const LearningMetrics& l = r.learning;
  EXPECT_EQ(keysOf(jl), (std::set<std::string>{"expected", "tp", "fp", "fn", "soft_claims", "reference_claims",
                                               "precision", "recall", "chance_precision", "chance_recall",
                                               "templates", "blank_frames"}));
  EXPECT_EQ(jl.at("expected").get<size_t>(), l.expected);
  EXPECT_EQ(jl.at("tp").get<size_t>(), l.tp);
  EXPECT_EQ(jl.at("fp").get<size_t>(), l.fp);
  EXPECT_EQ(jl.at("fn").get<size_t>(), l.fn);
  EXPECT_EQ(jl.at("soft_claims").get<size_t>(), l.soft_claims);
  EXPECT_EQ(jl.at("reference_claims").get<size_t>(), l.reference_claims);
  EXPECT_EQ(jl.at("precision").get<double>(), l.precision);
  EXPECT_EQ(jl.at("recall").get<double>(), l.recall);
  EXPECT_EQ(jl.at("chance_precision").get<double>(), l.chance_precision);
  EXPECT_EQ(jl.at("chance_recall").get<double>(), l.chance_recall);
  EXPECT_EQ(jl.at("templates").get<size_t>(), l.templates);
  EXPECT_EQ(jl.at("blank_frames").get<size_t>(), r.blank_frames);
  const Json& jt = run.at("timings");
  EXPECT_EQ(keysOf(jt),
            (std::set<std::string>{"describe_ms_per_frame",
                                   "retrieval_ms_per_query",
                                   "learning_ms_per_frame",
                                   "ms_per_frame"}));
  EXPECT_EQ(jt.at("describe_ms_per_frame").get<double>(), r.timings.describe_ms_per_frame);
  EXPECT_EQ(jt.at("retrieval_ms_per_query").get<double>(), r.timings.retrieval_ms_per_query);
  EXPECT_EQ(jt.at("learning_ms_per_frame").get<double>(), r.timings.learning_ms_per_frame);
  // The table's ms/frame: describing plus learning-mode matching.
  EXPECT_EQ(jt.at("ms_per_frame").get<double>(),
            r.timings.describe_ms_per_frame + r.timings.learning_ms_per_frame);
}

TEST(WriteRunFolder, ResultsJsonEqualsTheMetricsFieldByField) {
  TwoTraversals c;
  DescriptorSpec loose = profileSpec("loose / 0.1", 0.1);
  loose.preset = "my_preset";
  const BenchmarkResult res = runBenchmark(
      {profileSpec(), loose, profileSpec()}, c.posing(), optionsFor(StorePath::kExact));
  // The hand case makes the fields differ, so a value under the wrong key shows.
  ASSERT_DOUBLE_EQ(res.runs[0].retrieval.recall_at_1, 4.0 / 7);
  ASSERT_DOUBLE_EQ(res.runs[0].retrieval.recall_at_5, 5.0 / 7);
  ASSERT_DOUBLE_EQ(res.runs[0].retrieval.r_at_100p, 2.0 / 7);
  ASSERT_EQ(res.runs[0].learning.tp, 2u);
  ASSERT_EQ(res.runs[0].learning.fn, 4u);

  const fs::path dir = testing::freshDir("run_folder_fields");
  const Json context = {{"command_line", "bench --test"},
                        {"dataset", {{"posing", "two_traversals"}}}};
  writeRunFolder(res, context, dir);
  const Json j = Json::parse(testing::slurp(dir / "results.json"));
  EXPECT_EQ(j.at("command_line"), "bench --test");
  EXPECT_EQ(j.at("dataset"), context["dataset"]);
  EXPECT_EQ(j.at("num_refs").get<size_t>(), 8u);
  EXPECT_EQ(j.at("num_queries").get<size_t>(), 8u);
  EXPECT_EQ(j.at("decode_ms_per_frame").get<double>(), res.decode_ms_per_frame);
  EXPECT_EQ(j.at("bad_frames"), Json::array());
  ASSERT_EQ(j.at("runs").size(), 3u);
  // Folder names: the label with [^A-Za-z0-9_.-] as '_', a repeated label numbered.
  const std::vector<std::string> folders = {"profile", "loose___0.1", "profile_2"};
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const Json& run = j["runs"][i];
    const DescriptorResult& r = res.runs[i];
    EXPECT_EQ(run.at("label"), r.spec.label);
    EXPECT_EQ(run.at("descriptor"), "intensity_profile");
    EXPECT_EQ(run.at("source"), "hand-made");
    EXPECT_EQ(run.at("options"), r.resolved_options);
    EXPECT_EQ(run.at("options").at("vt_match_threshold").get<double>(), i == 1 ? 0.1 : 0.025);
    EXPECT_EQ(run.at("folder"), folders[i]);
    EXPECT_FALSE(run.contains("skipped"));
    expectJsonEqualsMetrics(run, r);

    // The CSV files hold the same matches, curve and events.
    const fs::path sub = dir / folders[i];
    const std::vector<MatchRow> rows = readMatchesCsv(sub / "matches.csv");
    size_t k = 0;
    for (const auto& qm : r.matches) {
      for (size_t rank = 0; rank < qm.best.size(); ++rank, ++k) {
        ASSERT_LT(k, rows.size());
        EXPECT_EQ(rows[k].query, qm.query);
        EXPECT_EQ(rows[k].rank, rank + 1);
        EXPECT_EQ(rows[k].ref, qm.best[rank].id);
        EXPECT_EQ(rows[k].distance, qm.best[rank].error);
      }
    }
    EXPECT_EQ(k, rows.size());
    EXPECT_EQ(k, 64u);  // 8 queries x 8 refs
    const std::vector<PrPoint> curve = readPrCsv(sub / "pr.csv");
    ASSERT_EQ(curve.size(), r.retrieval.curve.size());
    for (size_t p = 0; p < curve.size(); ++p) {
      EXPECT_EQ(curve[p].threshold, r.retrieval.curve[p].threshold);
      EXPECT_EQ(curve[p].precision, r.retrieval.curve[p].precision);
      EXPECT_EQ(curve[p].recall, r.retrieval.curve[p].recall);
    }
    const auto events = readTemplatesCsv(sub / "templates.csv");
    ASSERT_EQ(events.size(), r.events.size());
    for (size_t f = 0; f < events.size(); ++f) {
      EXPECT_EQ(events[f].frame, r.events[f].frame);
      EXPECT_EQ(events[f].template_id, r.events[f].template_id);
      EXPECT_EQ(events[f].is_new, r.events[f].is_new);
    }
    for (const char* file : {"templates.png", "distance.png"})
      EXPECT_TRUE(fs::is_regular_file(sub / file)) << file;
  }
  EXPECT_TRUE(j["runs"][0].at("preset").is_null());
  EXPECT_EQ(j["runs"][1].at("preset"), "my_preset");
  // The same options give the same metrics; the looser threshold others.
  EXPECT_EQ(j["runs"][0]["retrieval"], j["runs"][2]["retrieval"]);
  EXPECT_NE(j["runs"][0]["learning"], j["runs"][1]["learning"]);
  for (const char* file : {"pr.png", "templates.png", "distance.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / file));
}

TEST(WriteRunFolder, SkippedRunsAndBadFramesAreListed) {
  MemorySequence seq(flats({10, 0, 100, 200, 102, 198}), {{1, ErrorKind::kInput}});
  GroundTruth gt(6, 6);
  gt.add(4, 2);
  gt.add(5, 3);
  DescriptorSpec wide = profileSpec("wide");
  wide.options["template_x_size"] = 9;
  wide.optional = true;
  BenchmarkOptions o = optionsFor(StorePath::kExact);
  o.skip_bad_frames = true;
  const BenchmarkResult res = runBenchmark({wide, profileSpec()}, Posing{&seq, nullptr, &gt, 1}, o);
  const fs::path dir = testing::freshDir("run_folder_skipped");
  writeRunFolder(res, Json::object(), dir);
  const Json j = Json::parse(testing::slurp(dir / "results.json"));
  EXPECT_EQ(j.at("bad_frames"),
            Json::parse(R"([{"frame": 1, "error": "mem1: cannot decode image"}])"));
  const Json& skipped = j.at("runs").at(0);
  EXPECT_EQ(skipped.at("skipped"), res.runs[0].skipped);
  EXPECT_TRUE(skipped.at("folder").is_null());
  EXPECT_FALSE(skipped.contains("retrieval"));
  EXPECT_FALSE(skipped.contains("learning"));
  EXPECT_FALSE(fs::exists(dir / "wide"));
  const Json& ran = j.at("runs").at(1);
  EXPECT_EQ(ran.at("folder"), "profile");
  expectJsonEqualsMetrics(ran, res.runs[1]);
  EXPECT_EQ(ran["retrieval"]["recall_at_1"].get<double>(), 1.0);
  // Matches in the file name frame numbers: f4 -> 2, f5 -> 3.
  const std::vector<MatchRow> rows = readMatchesCsv(dir / "profile" / "matches.csv");
  std::map<uint32_t, uint32_t> first;
  for (const MatchRow& row : rows)
    if (row.rank == 1) first[row.query] = row.ref;
  EXPECT_EQ(first, (std::map<uint32_t, uint32_t>{{2, 0}, {3, 0}, {4, 2}, {5, 3}}));
}

TEST(WriteRunFolder, CountsOfRefsAndQueriesAreThoseOfTheTraversals) {
  // 3 refs, 2 queries: the two counts differ, so neither can stand in for the other.
  MemorySequence ref(flats({10, 100, 200})), query(flats({12, 198}));
  GroundTruth gt(2, 3);
  gt.add(0, 0);
  gt.add(1, 2);
  const BenchmarkResult res =
      runBenchmark({profileSpec()}, Posing{&ref, &query, &gt, 1}, optionsFor(StorePath::kExact));
  EXPECT_EQ(res.num_refs, 3u);
  EXPECT_EQ(res.num_queries, 2u);
  const Json j = resultsJson(res, Json::object());
  EXPECT_EQ(j.at("num_refs").get<size_t>(), 3u);
  EXPECT_EQ(j.at("num_queries").get<size_t>(), 2u);
  EXPECT_EQ(res.runs[0].distances.rows, 2);  // queries x refs
  EXPECT_EQ(res.runs[0].distances.cols, 3);
}

TEST(FormatTable, EachRowShowsItsRunsMetricsInTheHeaderOrder) {
  TwoTraversals c;
  DescriptorSpec wide = profileSpec("wide");
  wide.options["template_x_size"] = 9;
  wide.optional = true;
  const BenchmarkResult res =
      runBenchmark({profileSpec(), wide}, c.posing(), optionsFor(StorePath::kExact));
  std::istringstream table(formatTable(res));
  std::string header, row, skipped, chance, warning;
  std::getline(table, header);
  std::getline(table, row);
  std::getline(table, skipped);
  std::getline(table, chance);
  std::getline(table, warning);
  auto words = [](const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> w;
    for (std::string x; in >> x;) w.push_back(x);
    return w;
  };
  EXPECT_EQ(words(header), (std::vector<std::string>{"descriptor", "queries", "AUC", "R@100P", "R@1", "R@5", "TP",
                                                     "FP", "FN", "templates", "ms/frame"}));
  // 7 queries with a true pair; 191/420 = 0.4548, 2/7 = 0.2857, 4/7 = 0.5714,
  // 5/7 = 0.7143; TP 2, FP 2, FN 4, 11 templates.
  std::vector<std::string> w = words(row);
  ASSERT_EQ(w.size(), 11u) << row;
  w.pop_back();  // the time varies
  EXPECT_EQ(w, (std::vector<std::string>{"profile", "7", "0.455", "0.286", "0.571", "0.714", "2", "2", "4", "11"}));
  EXPECT_EQ(skipped.rfind("wide", 0), 0u) << skipped;
  EXPECT_NE(skipped.find("skipped: "), std::string::npos) << skipped;
  // The chance row: a random ranking's AUC, R@100P, R@1, R@5 on the same queries.
  const RetrievalChance& rc = res.runs[0].retrieval.chance;
  char want[128];
  std::snprintf(want, sizeof want, "%.3f %.3f %.3f %.3f", rc.auc, rc.r_at_100p, rc.recall_at_1, rc.recall_at_5);
  EXPECT_EQ(chance.rfind("chance (random ranking)", 0), 0u) << chance;
  std::vector<std::string> cw = words(chance);
  ASSERT_EQ(cw.size(), 7u) << chance;
  EXPECT_EQ(cw[3] + " " + cw[4] + " " + cw[5] + " " + cw[6], want);
  // Seven queries are too few to say much, and the table says so.
  EXPECT_EQ(warning, "warning: profile scores 7 queries (fewer than 20): its numbers say little; give more queries "
                     "with ground truth");
  // One sequence: the gap is named.
  BenchmarkResult one = res;
  one.two_traversals = false;
  EXPECT_TRUE(testing::has(gapWarnings(one), "scores 7 queries (fewer than 20): its numbers say little; with --min-gap 2, "
                                             "try a smaller gap or more data"));
}

TEST(FormatTable, AGapThatDropsMostOfTheGroundTruthIsNamed) {
  BenchmarkResult res;
  res.min_gap = 50;
  res.gt_pairs = 11;
  res.dropped_by_gap = 217;
  EXPECT_EQ(gapWarnings(res), "warning: --min-gap 50 drops 217 of 228 ground-truth rows (pairs closer than the gap "
                              "are never compared)\n");
  res.dropped_by_gap = 11;  // half: no warning
  EXPECT_EQ(gapWarnings(res), "");
  res.dropped_by_gap = 12;
  EXPECT_NE(gapWarnings(res), "");
}

}  // namespace
}  // namespace ratvision::eval
