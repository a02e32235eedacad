#include <gtest/gtest.h>

#include <cmath>

#include "matching/local_view.h"
#include "matching/template_store.h"

namespace ratvision::matching {
namespace {
using descriptors::DenseDescriptor;

// One-cell templates compared by plain L1: the error is |a - b|.
TemplateStore l1Store() {
  descriptors::ShiftedSad c;
  c.total = true;
  c.mean_gate = false;
  return TemplateStore(1, 1, c, StorePath::kExact);
}
DenseDescriptor cell(double v) { return {1, 1, {v}}; }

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
}

TEST(LocalViewCells, ExpectationMakesAJumpTakeTwoFrames) {
  // Templates 0..9 at values 0, 1, ..., 9; window 4 around the previous best.
  TemplateStore store = l1Store();
  LocalViewCells learn(store, 0.2);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(learn.observe(cell(i), static_cast<uint32_t>(i)).is_new);
  TemplateStore copy = l1Store();
  for (int i = 0; i < 10; ++i) copy.add(cell(i));
  descriptors::LearningRules rules;
  rules.expectation_window = 4;
  LocalViewCells cells(copy, 0.2, rules);
  EXPECT_EQ(cells.observe(cell(0.05), 0).template_id, 0u);  // no expectation yet
  // A view of template 9: suppressed (9 - 0 > 4), so frame 1 cannot match it...
  LearningEvent e = cells.observe(cell(9.05), 1);
  EXPECT_TRUE(e.is_new);
  EXPECT_EQ(e.template_id, 10u);
  // ...but 9 was the unsuppressed best, so frame 2 expects it and matches.
  e = cells.observe(cell(9.0), 2);
  EXPECT_FALSE(e.is_new);
  EXPECT_EQ(e.template_id, 9u);
  // Within the window a template matches at once.
  e = cells.observe(cell(6.1), 3);
  EXPECT_EQ(e.template_id, 6u);
}

TEST(LocalViewCells, BlankFramesGoToTheReservedTemplate) {
  TemplateStore store = l1Store();
  LocalViewCells cells(store, 0.1);
  cells.observe(cell(0.5), 0);
  LearningEvent e = cells.observe(cell(0.0), 1, true);
  EXPECT_TRUE(e.blank());
  EXPECT_FALSE(e.is_new);
  EXPECT_TRUE(std::isinf(e.error));
  EXPECT_EQ(store.size(), 1u);  // nothing learnt
}

TEST(Activations, KyprouAndPrasserForms) {
  TemplateStore store = l1Store();
  store.add(cell(0.0));
  store.add(cell(0.3));
  store.add(cell(1.0));
  auto a = activations(store, store.prepare(cell(0.1)), 0.25);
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

TEST(TemplateStore, TotalErrorIsTheL1Distance) {
  descriptors::ShiftedSad c;
  c.total = true;
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    TemplateStore store(2, 2, c, path);
    store.add({2, 2, {0.0, 1.0, 0.2, 0.6}});
    Match m = store.compare(store.prepare({2, 2, {1.0, 1.0, 0.2, 0.2}}), 0);
    EXPECT_NEAR(m.error, 1.4, path == StorePath::kFast ? 0.01 : 1e-12);
  }
}

}  // namespace
}  // namespace ratvision::matching
