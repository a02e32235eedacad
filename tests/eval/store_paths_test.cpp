// One answer: the fast store path gives the exact path's results, to the
// bit, for every dense descriptor's defaults and every dense preset that
// fits the images, in both modes and both posings: the synthetic world, the
// corridor (two traversals, and played as one sequence) and Nordland. The
// distance matrix is off here, so that retrieval really runs the fast
// path's scan and re-scoring (with the matrix every error is exact anyway).
// The written files are compared byte for byte in tests/apps (Cli.*).
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "datasets/ground_truth.h"
#include "datasets/sequence.h"
#include "datasets/synthetic_world.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "eval/benchmark.h"
#include "tests/support/shared_data.h"

namespace ratvision::eval {
namespace {
namespace fs = std::filesystem;

// The first n frames of a sequence.
class Prefix : public datasets::Sequence {
 public:
  Prefix(datasets::Sequence& s, size_t n) : s_(s), n_(n) {}
  size_t size() const override { return n_; }
  cv::Mat frame(size_t i) override { return s_.frame(i); }
  std::string frameName(size_t i) const override { return s_.frameName(i); }
  std::string source() const override { return s_.source(); }

 private:
  datasets::Sequence& s_;
  size_t n_;
};

// Two sequences played one after the other.
class Concatenated : public datasets::Sequence {
 public:
  Concatenated(datasets::Sequence& a, datasets::Sequence& b) : a_(a), b_(b) {}
  size_t size() const override { return a_.size() + b_.size(); }
  cv::Mat frame(size_t i) override { return i < a_.size() ? a_.frame(i) : b_.frame(i - a_.size()); }
  std::string frameName(size_t i) const override {
    return i < a_.size() ? a_.frameName(i) : b_.frameName(i - a_.size());
  }
  std::string source() const override { return a_.source() + " + " + b_.source(); }

 private:
  datasets::Sequence& a_;
  datasets::Sequence& b_;
};

// The dense descriptors' defaults and every dense preset, each skipped
// when it does not fit the images.
std::vector<DescriptorSpec> denseSpecs() {
  std::vector<DescriptorSpec> specs;
  for (const std::string name : {"intensity_profile", "ft_profile", "gabor_grid"})
    specs.push_back({name, "", "defaults", name, Json::object(), true, "", nullptr, ""});
  for (const auto& p : descriptors::builtinPresets()) {
    if (p.descriptor == "orb") continue;  // feature sets do not use the template store
    specs.push_back({p.name, p.name, p.source, p.descriptor, p.options, true, p.where, p.sequence, ""});
  }
  return specs;
}

void expectSameAnswers(const Posing& posing, const std::string& what, size_t expected_runs) {
  BenchmarkOptions o;
  o.max_matrix_frames = 0;
  o.threads = 2;
  o.store_path = matching::StorePath::kExact;
  const BenchmarkResult exact = runBenchmark(denseSpecs(), posing, o);
  o.store_path = matching::StorePath::kFast;
  const BenchmarkResult fast = runBenchmark(denseSpecs(), posing, o);
  ASSERT_EQ(fast.runs.size(), exact.runs.size());
  size_t ran = 0;
  for (size_t r = 0; r < fast.runs.size(); ++r) {
    const DescriptorResult& f = fast.runs[r];
    const DescriptorResult& e = exact.runs[r];
    const std::string where = what + " " + e.spec.label;
    ASSERT_EQ(f.skipped, e.skipped) << where;
    if (!e.skipped.empty()) continue;
    ++ran;
    // Retrieval: every query's ranked list.
    ASSERT_EQ(f.matches.size(), e.matches.size()) << where;
    size_t differing = 0;
    for (size_t q = 0; q < e.matches.size(); ++q) {
      const auto& a = f.matches[q];
      const auto& b = e.matches[q];
      bool same = a.query == b.query && a.ref_end == b.ref_end && a.best.size() == b.best.size();
      for (size_t i = 0; same && i < a.best.size(); ++i)
        same = a.best[i].id == b.best[i].id && a.best[i].error == b.best[i].error && a.best[i].shift == b.best[i].shift;
      differing += same ? 0 : 1;
    }
    EXPECT_EQ(differing, 0u) << where << ": queries whose ranked matches differ";
    // Learning: every frame's decision and error.
    ASSERT_EQ(f.events.size(), e.events.size()) << where;
    size_t differing_events = 0;
    for (size_t i = 0; i < e.events.size(); ++i) {
      const auto& a = f.events[i];
      const auto& b = e.events[i];
      differing_events += (a.frame == b.frame && a.template_id == b.template_id && a.is_new == b.is_new &&
                           (a.error == b.error || (a.error != a.error && b.error != b.error)))
                              ? 0
                              : 1;
    }
    EXPECT_EQ(differing_events, 0u) << where << ": frames whose learning event differs";
    // The metrics follow; compared to the bit.
    EXPECT_EQ(f.retrieval.auc, e.retrieval.auc) << where;
    EXPECT_EQ(f.retrieval.r_at_100p, e.retrieval.r_at_100p) << where;
    EXPECT_EQ(f.retrieval.recall_at_1, e.retrieval.recall_at_1) << where;
    EXPECT_EQ(f.retrieval.max_f1, e.retrieval.max_f1) << where;
    EXPECT_EQ(f.retrieval.curve.size(), e.retrieval.curve.size()) << where;
    EXPECT_EQ(f.learning.tp, e.learning.tp) << where;
    EXPECT_EQ(f.learning.fp, e.learning.fp) << where;
    EXPECT_EQ(f.learning.templates, e.learning.templates) << where;
  }
  EXPECT_EQ(ran, expected_runs) << what << ": descriptor runs that fit the images";
}

TEST(StorePaths, SyntheticWorldFastEqualsExact) {
  // A smaller world than the default (about 470 frames in two laps) keeps
  // the test short; every preset that fits 320x240 runs.
  datasets::SynthOptions so;
  so.loop_width = 5.0;
  so.loop_height = 4.0;
  datasets::SyntheticWorld world(so);
  const datasets::GroundTruth gt = datasets::revisitsFromPoses(world.poses(), 0.5, 50, -1.0);
  auto seq = datasets::openSynthetic(std::move(world));
  Posing p;
  p.ref = seq.get();
  p.gt = &gt;
  expectSameAnswers(p, "synthetic", 13);
}

TEST(StorePaths, CorridorFastEqualsExactInBothPosings) {
  const fs::path root = testing::sharedData("corridor-160x120");
  RATVISION_REQUIRE_SHARED_DATA(root);
  auto ref = datasets::openImageFolder(root / "ref");
  auto query = datasets::openImageFolder(root / "query");
  const datasets::GroundTruth gt = datasets::loadMatchList(root / "ground_truth.csv", query->size(), ref->size());
  Posing two;
  two.ref = ref.get();
  two.query = query.get();
  two.gt = &gt;
  expectSameAnswers(two, "corridor, two traversals", 12);
  Concatenated one_seq(*ref, *query);
  const datasets::GroundTruth gt1 = gt.asOneSequence();
  Posing one;
  one.ref = &one_seq;
  one.gt = &gt1;
  one.min_gap = 50;
  expectSameAnswers(one, "corridor, one sequence", 12);
}

TEST(StorePaths, NordlandFastEqualsExact) {
  const fs::path root = testing::sharedData("nordland-64x32");
  RATVISION_REQUIRE_SHARED_DATA(root);
  auto summer = datasets::openImageFolder(root / "summer");
  auto winter = datasets::openImageFolder(root / "winter");
  const datasets::GroundTruth all =
      datasets::loadMatchList(root / "ground_truth.csv", winter->size(), summer->size());
  // The first 400 frames of each season (the pairs among them) keep the test short.
  constexpr uint32_t kFrames = 400;
  Prefix s(*summer, kFrames), w(*winter, kFrames);
  datasets::GroundTruth gt(kFrames, kFrames);
  for (uint32_t q = 0; q < kFrames; ++q)
    for (uint32_t r : all.refsOf(q))
      if (r < kFrames) gt.add(q, r);
  Posing p;
  p.ref = &s;
  p.query = &w;
  p.gt = &gt;
  expectSameAnswers(p, "nordland", 12);
}

}  // namespace
}  // namespace ratvision::eval
