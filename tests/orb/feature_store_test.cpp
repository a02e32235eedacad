// The feature store: brute force against a plain loop over the formula, LSH
// against brute force, eligibility (`end`), empty sets, learning mode.
#include <gtest/gtest.h>

#include "common/error.h"
#include "matching/feature_matching.h"
#include "matching/feature_store.h"
#include "matching/local_view.h"
#include "test_features.h"

namespace ratvision::matching {
namespace {
using descriptors::FeatureMatching;
using descriptors::FeatureSet;

FeatureMatching opts(const std::string& index) {
  FeatureMatching m;
  m.index = index;
  return m;
}

struct World {
  std::vector<FeatureSet> templates, queries;
  std::vector<uint32_t> truth;  // template each query was made from
};

// n templates of 150 random features; queries are noisy revisits (24 of 256
// bits flipped per feature, 30% of features replaced) of every 7th one.
World makeWorld(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  World w;
  for (int i = 0; i < n; ++i) w.templates.push_back(testing::featureSet(testing::randomRows(rng, 150)));
  for (int i = 0; i < n; i += 7) {
    w.queries.push_back(testing::perturb(w.templates[i], rng, 24, 0.3));
    w.truth.push_back(static_cast<uint32_t>(i));
  }
  return w;
}

TEST(FeatureStore, BruteForceMatchesAPlainDoubleLoop) {
  const World w = makeWorld(40, 3);
  FeatureStore store(opts("brute_force"));
  for (const auto& t : w.templates) store.add(t);
  const FeatureMatching m = opts("brute_force");
  for (const FeatureSet& q : w.queries) {
    std::vector<Match> all;
    const auto top = store.best(q, 40, 5, &all);
    ASSERT_EQ(all.size(), 40u);
    ASSERT_EQ(top.size(), 5u);
    // Reference: every template's distance, then the 5 lowest (ties: lowest id).
    std::vector<std::pair<double, uint32_t>> ref;
    for (uint32_t id = 0; id < 40; ++id) {
      const size_t count = matchFeatures(q.descriptors, w.templates[id].descriptors, m).size();
      const double d = featureDistance(count, q.descriptors.rows, w.templates[id].descriptors.rows);
      EXPECT_EQ(all[id].id, id);
      EXPECT_DOUBLE_EQ(all[id].error, d);
      ref.emplace_back(d, id);
    }
    std::sort(ref.begin(), ref.end());
    for (size_t r = 0; r < 5; ++r) {
      EXPECT_EQ(top[r].id, ref[r].second);
      EXPECT_DOUBLE_EQ(top[r].error, ref[r].first);
    }
  }
}

TEST(FeatureStore, LshBestAgreesWithBruteForce) {
  const World w = makeWorld(300, 5);
  FeatureStore store(opts("lsh"));
  for (const auto& t : w.templates) store.add(t);
  EXPECT_EQ(store.numFeatures(), 300u * 150u);
  size_t agree = 0, truth = 0;
  for (size_t i = 0; i < w.queries.size(); ++i) {
    const auto brute = store.bestBruteForce(w.queries[i], 300, 1);
    std::vector<Match> all;
    const auto lsh = store.bestLsh(w.queries[i], 300, 1, &all);
    ASSERT_EQ(lsh.size(), 1u);
    EXPECT_LE(all.size(), 10u);  // only the candidates are scored
    agree += lsh[0].id == brute[0].id;
    truth += brute[0].id == w.truth[i];
    // The LSH best is exactly scored, so it can never beat brute force.
    EXPECT_GE(lsh[0].error, brute[0].error);
  }
  const double n = static_cast<double>(w.queries.size());
  EXPECT_EQ(truth, w.queries.size());   // the noisy copies are findable at all
  EXPECT_GE(static_cast<double>(agree) / n, 0.95);
}

TEST(FeatureStore, EndIsRespected) {
  const World w = makeWorld(80, 11);
  for (const std::string index : {"lsh", "brute_force"}) {
    FeatureStore store(opts(index));
    for (const auto& t : w.templates) store.add(t);
    // Query made from template 70: with end 70 it must not come back.
    const FeatureSet& q = w.queries[10];
    ASSERT_EQ(w.truth[10], 70u);
    EXPECT_EQ(store.best(q, 80, 1)[0].id, 70u) << index;
    std::vector<Match> all;
    const auto top = store.best(q, 70, 5, &all);
    ASSERT_EQ(top.size(), 5u) << index;
    for (const Match& m : top) EXPECT_LT(m.id, 70u) << index;
    for (const Match& m : all) EXPECT_LT(m.id, 70u) << index;
    for (uint32_t c : store.voteCandidates(q, 70, 50)) EXPECT_LT(c, 70u);
    EXPECT_TRUE(store.best(q, 0, 5).empty()) << index;
    EXPECT_EQ(store.best(q, 3, 5).size(), 3u) << index;
  }
}

TEST(FeatureStore, EmptySetsGiveDistanceOne) {
  std::mt19937 rng(1);
  const FeatureSet empty = testing::featureSet(cv::Mat());
  const FeatureSet full = testing::featureSet(testing::randomRows(rng, 50));
  for (const std::string index : {"lsh", "brute_force"}) {
    FeatureStore store(opts(index));
    EXPECT_TRUE(store.best(full, 10, 3).empty());
    EXPECT_FALSE(store.bestForLearning(full, 0.5));
    store.add(empty);
    store.add(full);
    store.add(FeatureSet{});  // default-constructed: no Mat at all
    std::vector<Match> all;
    auto top = store.best(empty, 3, 3, &all);
    ASSERT_EQ(top.size(), 3u) << index;
    for (const Match& m : top) EXPECT_DOUBLE_EQ(m.error, 1.0) << index;
    EXPECT_EQ(top[0].id, 0u);  // all tie: lowest id first
    top = store.best(full, 3, 3, &all);
    EXPECT_EQ(top[0].id, 1u) << index;
    EXPECT_DOUBLE_EQ(top[0].error, 0.0) << index;
    EXPECT_DOUBLE_EQ(top[1].error, 1.0) << index;
    EXPECT_DOUBLE_EQ(store.distance(full, 0), 1.0);
  }
}

TEST(FeatureStore, DenseValuesAreAnInputError) {
  FeatureStore store(opts("brute_force"));
  EXPECT_THROW(store.add(descriptors::DenseDescriptor{1, 1, {0.5}}), Error);
}

TEST(FeatureStore, BadOptionsAreRejected) {
  auto bad = [](auto edit) {
    FeatureMatching m;
    edit(m);
    EXPECT_THROW(FeatureStore{m}, Error);
  };
  bad([](FeatureMatching& m) { m.index = "kdtree"; });
  bad([](FeatureMatching& m) { m.ratio = 0; });
  bad([](FeatureMatching& m) { m.ratio = 1.0, m.mutual = false; });
  bad([](FeatureMatching& m) { m.lsh_key_bits = 40; });
  bad([](FeatureMatching& m) { m.candidates = 0; });
  bad([](FeatureMatching& m) { m.lsh_neighbours = 0; });
}

TEST(FeatureStore, LearningModeRecognisesRevisits) {
  const World w = makeWorld(30, 9);
  FeatureStore store(opts("lsh"));
  LocalViewCells cells(store, 0.8);
  for (uint32_t f = 0; f < 30; ++f) EXPECT_TRUE(cells.observe(w.templates[f], f).is_new);
  for (size_t i = 0; i < w.queries.size(); ++i) {
    const LearningEvent e = cells.observe(w.queries[i], static_cast<uint32_t>(30 + i));
    EXPECT_FALSE(e.is_new);
    EXPECT_EQ(e.template_id, w.truth[i]);
    EXPECT_LT(e.error, 0.8);
  }
}

TEST(FeatureStore, GeometricCheckKeepsAConsistentMatch) {
  // Keypoints of the revisit moved by one translation: all true matches are
  // inliers; a template with the same descriptors at shuffled positions is not.
  std::mt19937 rng(4);
  FeatureSet a = testing::featureSet(testing::randomRows(rng, 100));
  std::uniform_real_distribution<float> pos(0, 300);
  for (auto& k : a.keypoints) k.pt = {pos(rng), pos(rng)};
  FeatureSet scrambled = a;
  for (auto& k : scrambled.keypoints) k.pt = {pos(rng), pos(rng)};
  FeatureSet q = a;
  for (auto& k : q.keypoints) k.pt += cv::Point2f(5.f, 3.f);
  FeatureMatching m = opts("brute_force");
  m.geometric_check = true;
  FeatureStore store(m);
  store.add(scrambled);
  store.add(a);
  std::vector<Match> all;
  const auto top = store.best(q, 2, 2, &all);
  EXPECT_EQ(top[0].id, 1u);
  EXPECT_LT(top[0].error, 0.1);
  EXPECT_GT(all[0].error, 0.5);  // same descriptors, no consistent geometry
}

}  // namespace
}  // namespace ratvision::matching
