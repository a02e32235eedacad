// Local view cells: the match threshold and the expectation window on both
// sides of their edges and on both store paths, the two-frame jump, blank
// frames, and the two activation forms.
#include <gtest/gtest.h>

#include <cmath>

#include "matching/local_view.h"
#include "matching/template_store.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;

constexpr StorePath kPaths[] = {StorePath::kExact, StorePath::kFast};

// One-cell templates compared by plain L1: the error is |a - b|.
TemplateStore l1Store() {
  descriptors::ShiftedSad c;
  c.total = true;
  c.mean_gate = false;
  return TemplateStore(1, 1, c, StorePath::kExact);
}
DenseDescriptor cell(double v) { return {1, 1, {v}}; }

// One-cell templates on a grid where both paths are exact: value_max 255/256
// makes the fast path's step 1/256 (255 / (255/256) = 256), so a cell k/256
// is byte k and the error |a - b| = |k_a - k_b| / 256 is a binary fraction on
// both paths. The mean gate is on (OpenRatSLAM's default).
TemplateStore gridStore(StorePath path) {
  descriptors::ShiftedSad c;
  c.value_max = 255.0 / 256.0;
  return TemplateStore(1, 1, c, path);
}
DenseDescriptor grid(int k) { return cell(k / 256.0); }

descriptors::LearningRules window(int w) {
  descriptors::LearningRules r;
  r.expectation_window = w;
  return r;
}

TEST(LocalViewCells, MatchesUnderTheThresholdElseLearns) {
  TemplateStore store = l1Store();
  LocalViewCells cells(store, 0.1);
  EXPECT_TRUE(cells.observe(cell(0.5), 0).is_new);
  LearningEvent e = cells.observe(cell(0.55), 1);
  EXPECT_FALSE(e.is_new);
  EXPECT_EQ(e.template_id, 0u);
  EXPECT_NEAR(e.error, 0.05, 1e-12);
  e = cells.observe(cell(0.7), 2);
  EXPECT_TRUE(e.is_new);
  EXPECT_EQ(e.template_id, 1u);
  EXPECT_NEAR(e.error, 0.2, 1e-12);  // the best error it did not accept
  EXPECT_EQ(store.size(), 2u);
}

TEST(LocalViewCells, MatchThresholdIsInclusiveOnBothPathsWithAndWithoutAWindow) {
  // Threshold 8/256; template at 128/256. A view at 128 +- 8 has error
  // exactly 8/256 (matches); at 128 +- 9 it has 9/256 (learns). 9/256 also
  // passes the mean gate (9/256 < 8/256 + 0.005), so the threshold decides.
  const double threshold = 8.0 / 256;
  for (StorePath path : kPaths) {
    for (int w : {0, 3}) {  // learning search, and the expectation-window search
      for (int sign : {1, -1}) {
        for (int d : {8, 9}) {
          TemplateStore store = gridStore(path);
          LocalViewCells cells(store, threshold, window(w));
          ASSERT_TRUE(cells.observe(grid(128), 0).is_new);
          const LearningEvent e = cells.observe(grid(128 + sign * d), 1);
          const std::string where = toString(path) + " window " + std::to_string(w) + " d " + std::to_string(sign * d);
          EXPECT_EQ(e.error, d / 256.0) << where;
          EXPECT_EQ(e.is_new, d == 9) << where;
          EXPECT_EQ(e.template_id, d == 9 ? 1u : 0u) << where;
          EXPECT_EQ(store.size(), d == 9 ? 2u : 1u) << where;
        }
      }
    }
  }
}

// A store of 16 one-cell templates, template k at (16 k)/256, 16 steps apart.
TemplateStore sixteen(StorePath path) {
  TemplateStore store = gridStore(path);
  for (int k = 0; k < 16; ++k) store.add(grid(16 * k));
  return store;
}

TEST(LocalViewCells, ExpectationWindowEdgeOnBothPaths) {
  // Window 3 around the previous best 6: templates 3..9 (|id - 6| <= 3) can
  // match, 2 and 10 cannot. A view 1/256 from template t (error 1/256 <=
  // threshold 2/256) matches t inside the window; outside, the best in the
  // window is 16/256 or more away, so the frame becomes template 16.
  const double threshold = 2.0 / 256;
  for (StorePath path : kPaths) {
    for (int target : {9, 10, 3, 2}) {
      TemplateStore store = sixteen(path);
      LocalViewCells cells(store, threshold, window(3));
      const LearningEvent first = cells.observe(grid(16 * 6), 0);
      ASSERT_FALSE(first.is_new);
      ASSERT_EQ(first.template_id, 6u);
      const LearningEvent e = cells.observe(grid(16 * target + 1), 1);
      const bool inside = std::abs(target - 6) <= 3;
      const std::string where = toString(path) + " target " + std::to_string(target);
      EXPECT_EQ(e.is_new, !inside) << where;
      EXPECT_EQ(e.template_id, inside ? static_cast<uint32_t>(target) : 16u) << where;
      // Outside, the nearest in the window: template 9 (144) for 161, 3 (48) for 33.
      const int outside_steps = target > 6 ? 161 - 144 : 48 - 33;
      EXPECT_EQ(e.error, (inside ? 1 : outside_steps) / 256.0) << where;
    }
  }
}

TEST(LocalViewCells, AJumpOutsideTheWindowTakesTwoFramesOnBothPaths) {
  // Window 3, threshold 2/256. Frame 0 matches template 0. Frame 1 views
  // template 12 from d steps away: suppressed (12 - 0 > 3), so it becomes
  // template 16 (whose id is 4 away from 12: outside a window around 16...
  // only 13..19). Frame 2 views template 12 exactly.
  //  - d = 2: 12 was the unsuppressed best with error 2/256 <= threshold, so
  //    frame 2 expects 12 and matches it (template 16, 2/256 away, is 4 ids
  //    from 12: suppressed).
  //  - d = 3: 12 did not match (3/256 > threshold), so frame 2 expects frame
  //    1's own template 16; 12 is outside 13..19 and 16 is 3/256 away: new.
  const double threshold = 2.0 / 256;
  for (StorePath path : kPaths) {
    for (int d : {2, 3}) {
      TemplateStore store = sixteen(path);
      LocalViewCells cells(store, threshold, window(3));
      ASSERT_EQ(cells.observe(grid(0), 0).template_id, 0u);
      const LearningEvent jump = cells.observe(grid(16 * 12 + d), 1);
      ASSERT_TRUE(jump.is_new);
      ASSERT_EQ(jump.template_id, 16u);
      const LearningEvent e = cells.observe(grid(16 * 12), 2);
      const std::string where = toString(path) + " d " + std::to_string(d);
      if (d == 2) {
        EXPECT_FALSE(e.is_new) << where;
        EXPECT_EQ(e.template_id, 12u) << where;
        EXPECT_EQ(e.error, 0.0) << where;
      } else {
        EXPECT_TRUE(e.is_new) << where;
        EXPECT_EQ(e.template_id, 17u) << where;
        EXPECT_EQ(e.error, 3.0 / 256) << where;
      }
    }
  }
}

TEST(LocalViewCells, WithoutAWindowAnyTemplateMatches) {
  // No window (0): views of templates far apart in id match at once.
  TemplateStore store = sixteen(StorePath::kExact);
  LocalViewCells cells(store, 2.0 / 256);
  for (int k : {0, 15, 0, 8}) {
    const LearningEvent e = cells.observe(grid(16 * k), 0);
    EXPECT_FALSE(e.is_new) << k;
    EXPECT_EQ(e.template_id, static_cast<uint32_t>(k));
  }
}

TEST(LocalViewCells, BlankFramesGoToTheReservedTemplate) {
  TemplateStore store = l1Store();
  LocalViewCells cells(store, 0.1);
  cells.observe(cell(0.5), 0);
  LearningEvent e = cells.observe(cell(0.0), 1, true);
  EXPECT_TRUE(e.blank());
  EXPECT_EQ(e.template_id, kBlankTemplate);
  EXPECT_FALSE(e.is_new);
  EXPECT_TRUE(std::isinf(e.error));
  EXPECT_EQ(store.size(), 1u);  // nothing learnt
}

TEST(LocalViewCells, BlankFramesLeaveTheExpectationAlone) {
  // Window 3: after template 1, a blank frame, then a view of template 4
  // (3 ids from 1) still matches; the blank frame moved no expectation.
  TemplateStore store = sixteen(StorePath::kExact);
  LocalViewCells cells(store, 2.0 / 256, window(3));
  ASSERT_EQ(cells.observe(grid(16), 0).template_id, 1u);
  ASSERT_TRUE(cells.observe(grid(16 * 15), 1, true).blank());
  const LearningEvent e = cells.observe(grid(16 * 4), 2);
  EXPECT_FALSE(e.is_new);
  EXPECT_EQ(e.template_id, 4u);
}

TEST(Activations, KyprouAndPrasserForms) {
  TemplateStore store = l1Store();
  store.add(cell(0.0));
  store.add(cell(0.3));
  store.add(cell(1.0));
  auto a = activations(store, store.prepare(cell(0.1)), 0.25);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_NEAR(a[0], 0.15, 1e-12);
  EXPECT_NEAR(a[1], 0.05, 1e-12);
  EXPECT_EQ(a[2], 0.0);
  // 1/(d + eps) for d <= d_max, normalised: d = 1 and 3 -> 1/1.5 and 1/3.5.
  std::vector<Match> errors = {{0, 1.0, 0}, {1, 3.0, 0}, {2, 30.0, 0}};
  auto p = inverseActivations(errors, 3, 20.0, 0.5);
  const double w0 = 1 / 1.5, w1 = 1 / 3.5;
  EXPECT_NEAR(p[0], w0 / (w0 + w1), 1e-12);
  EXPECT_NEAR(p[1], w1 / (w0 + w1), 1e-12);
  EXPECT_EQ(p[2], 0.0);
}

TEST(Activations, ThresholdMinusErrorNeverNegativeOnBothPaths) {
  // Threshold 8/256, query 128/256: errors 0, 4, 8 (the edge: activation
  // 0), 12 (above: 0, not -4) and 8 below. Activations in units of 1/256:
  // 8, 4, 0, 0, 0.
  for (StorePath path : kPaths) {
    TemplateStore store = gridStore(path);
    for (int k : {128, 132, 136, 140, 120}) store.add(grid(k));
    const auto a = activations(store, store.prepare(grid(128)), 8.0 / 256);
    const std::vector<double> want = {8.0 / 256, 4.0 / 256, 0.0, 0.0, 0.0};
    EXPECT_EQ(a, want) << toString(path);
  }
}

TEST(Activations, InverseFormIncludesDMaxAndSumsToOne) {
  // d_max 3, eps 1: id 0 at d 1 -> 1/2; id 1 at d 3 (the edge, included) ->
  // 1/4; id 2 at 3.5 -> 0; id 3 absent -> 0; id 5 is past num_templates (4)
  // and ignored. Normalised: 1/2 / (3/4) = 2/3 and 1/4 / (3/4) = 1/3.
  const std::vector<Match> errors = {{0, 1.0, 0}, {1, 3.0, 0}, {2, 3.5, 0}, {5, 0.0, 0}};
  const auto p = inverseActivations(errors, 4, 3.0, 1.0);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_DOUBLE_EQ(p[0], 2.0 / 3);
  EXPECT_DOUBLE_EQ(p[1], 1.0 / 3);
  EXPECT_EQ(p[2], 0.0);
  EXPECT_EQ(p[3], 0.0);
  // Nothing within d_max: all zero, no division by zero.
  const auto none = inverseActivations({{0, 4.0, 0}}, 2, 3.0, 1.0);
  EXPECT_EQ(none, (std::vector<double>{0.0, 0.0}));
}

TEST(TemplateStore, TotalErrorIsTheL1Distance) {
  // |0 - 1| + |1 - 1| + |0.2 - 0.2| + |0.6 - 0.2| = 1.4; on the fast path
  // 0.2 and 0.6 are bytes 51 and 153 (exactly), so 357 / 255 = 1.4 as well.
  descriptors::ShiftedSad c;
  c.total = true;
  for (StorePath path : kPaths) {
    TemplateStore store(2, 2, c, path);
    store.add({2, 2, {0.0, 1.0, 0.2, 0.6}});
    Match m = store.compare(store.prepare({2, 2, {1.0, 1.0, 0.2, 0.2}}), 0);
    EXPECT_NEAR(m.error, 1.4, 1e-12);
  }
}

}  // namespace
}  // namespace ratvision::matching
