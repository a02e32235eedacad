// The feature store: brute force against a plain loop of the test's own,
// LSH against brute force, LSH voting (one vote per query feature and
// template, ties, the neighbour count, the distance cap, candidates >= k),
// eligibility (`end`), empty sets, the geometric check, learning mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "matching/feature_matching.h"
#include "matching/feature_store.h"
#include "matching/flann_lsh.h"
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
    // Reference: every template's distance by the plain rule, then the 5
    // lowest (ties: lowest id).
    std::vector<std::pair<double, uint32_t>> ref;
    for (uint32_t id = 0; id < 40; ++id) {
      const cv::Mat& t = w.templates[id].descriptors;
      const size_t count = testing::plainMatchCount(q.descriptors, t, m.ratio, m.mutual, m.max_hamming);
      const double d = testing::plainDistance(count, q.descriptors.rows, t.rows);
      EXPECT_EQ(all[id].id, id);
      EXPECT_DOUBLE_EQ(all[id].error, d);
      ref.emplace_back(d, id);
    }
    std::sort(ref.begin(), ref.end());
    for (size_t r = 0; r < 5; ++r) {
      EXPECT_EQ(top[r].id, ref[r].second);
      EXPECT_DOUBLE_EQ(top[r].error, ref[r].first);
    }
    EXPECT_LT(top[0].error, 0.9);  // the revisit is close: not every distance is 1
  }
}

cv::Mat stack(std::initializer_list<cv::Mat> parts) {
  cv::Mat out;
  for (const cv::Mat& p : parts) out.push_back(p);
  return out;
}

// LSH voting with one hash table: identical rows share a bucket whatever
// the seed's choice of key bits, and multi-probe level 2 reaches every
// bucket within 2 key bits, so rows within 2 bits of a query row are always
// found, and the votes below are exact.
FeatureMatching oneTable() {
  FeatureMatching m = opts("lsh");
  m.lsh_tables = 1;
  return m;
}

TEST(FeatureStore, AQueryFeatureVotesOncePerTemplate) {
  // Query {f, g1, g2}. Template 0 holds four copies of f (f's 4 nearest
  // neighbours are all there); template 1 holds g1 and g2. One vote per
  // feature and template: template 1 has 2 votes, template 0 has 1, so
  // template 1 ranks first. Counting every neighbour would give template 0
  // four votes and the first place.
  std::mt19937 rng(21);
  const cv::Mat f = testing::randomRows(rng, 1), g = testing::randomRows(rng, 2);
  const FeatureSet t0 = testing::featureSet(stack({f, f, f, f, testing::randomRows(rng, 4)}));
  const FeatureSet t1 = testing::featureSet(stack({g, testing::randomRows(rng, 4)}));
  const FeatureSet q = testing::featureSet(stack({f, g}));
  // Precondition: f's 4 nearest stored features are the 4 copies in template 0.
  FlannLsh lsh(LshParams{1, 12, 0, 0});
  lsh.add(t0.descriptors.ptr<uint8_t>(), 8);
  const auto found = lsh.knn(f.ptr<uint8_t>(), 1, 4, 8);
  ASSERT_EQ(found[0].size(), 4u);
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(found[0][i].id, i);
    EXPECT_EQ(found[0][i].distance, 0);
  }

  FeatureMatching m = oneTable();
  m.lsh_neighbours = 4;
  m.candidates = 1;
  FeatureStore store(m);
  store.add(t0);
  store.add(t1);
  EXPECT_EQ(store.voteCandidates(q, 2, 2), (std::vector<uint32_t>{1, 0}));
  EXPECT_EQ(store.voteCandidates(q, 2, 1), (std::vector<uint32_t>{1}));
  // With one candidate, only the most-voted template is scored exactly:
  // template 1, g1 and g2 matched, d = 1 - 2 / sqrt(3 * 6).
  std::vector<Match> all;
  const auto top = store.bestLsh(q, 2, 1, &all);
  ASSERT_EQ(top.size(), 1u);
  EXPECT_EQ(top[0].id, 1u);
  EXPECT_DOUBLE_EQ(top[0].error, 1.0 - 2.0 / std::sqrt(18.0));
  ASSERT_EQ(all.size(), 1u);
}

TEST(FeatureStore, VoteTiesGoToTheLowestId) {
  // A feature h in templates 0, 1 and 2: one vote each; the order is by id.
  std::mt19937 rng(22);
  const cv::Mat h = testing::randomRows(rng, 1);
  FeatureStore store(oneTable());
  for (int t = 0; t < 3; ++t) store.add(testing::featureSet(stack({testing::randomRows(rng, 3), h})));
  const FeatureSet q = testing::featureSet(h);
  EXPECT_EQ(store.voteCandidates(q, 3, 3), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(store.voteCandidates(q, 3, 2), (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(store.voteCandidates(q, 2, 3), (std::vector<uint32_t>{0, 1}));  // end 2: template 2 is not eligible
}

TEST(FeatureStore, EachQueryFeatureHasLshNeighboursVotes) {
  // h is in templates 0, 1 and 2 (distance 0 to each copy): with 2
  // neighbours per query feature it reaches two of them, with 3 all three.
  std::mt19937 rng(23);
  const cv::Mat h = testing::randomRows(rng, 1);
  for (int neighbours : {2, 3}) {
    FeatureMatching m = oneTable();
    m.lsh_neighbours = neighbours;
    FeatureStore store(m);
    for (int t = 0; t < 3; ++t) store.add(testing::featureSet(stack({h, testing::randomRows(rng, 3)})));
    EXPECT_EQ(store.voteCandidates(testing::featureSet(h), 3, 10).size(), static_cast<size_t>(neighbours));
  }
}

cv::Mat flipBits(cv::Mat row, std::initializer_list<int> bits) {
  row = row.clone();
  for (int b : bits) row.at<uint8_t>(0, b / 8) ^= static_cast<uint8_t>(1u << (b % 8));
  return row;
}

// Template 0 holds f with 1 bit flipped, template 1 f with 2 bits flipped.
void addNearCopies(FeatureStore& store, const cv::Mat& f, std::mt19937& rng) {
  store.add(testing::featureSet(stack({testing::randomRows(rng, 3), flipBits(f, {100})})));
  store.add(testing::featureSet(stack({flipBits(f, {7, 200}), testing::randomRows(rng, 3)})));
}

TEST(FeatureStore, VotingDistanceCapIsInclusive) {
  // Cap 1 bit: the 1-bit copy votes, the 2-bit copy is too far. Cap 2: both.
  std::mt19937 rng(24);
  const cv::Mat f = testing::randomRows(rng, 1);
  FeatureMatching m = oneTable();
  m.lsh_multi_probe = 2;
  m.max_hamming = 1;
  FeatureStore store(m);
  addNearCopies(store, f, rng);
  EXPECT_EQ(store.voteCandidates(testing::featureSet(f), 2, 10), (std::vector<uint32_t>{0}));
  m.max_hamming = 2;
  FeatureStore wider(m);
  addNearCopies(wider, f, rng);
  EXPECT_EQ(wider.voteCandidates(testing::featureSet(f), 2, 10), (std::vector<uint32_t>{0, 1}));
}

TEST(FeatureStore, NeighboursAreDistinctStoredFeatures) {
  // feature_store.h: "each query feature's lsh_neighbours nearest distinct
  // stored features ... vote". With 4 tables the 1-bit copy is a candidate
  // once per table; counted once, it leaves the second neighbour slot to the
  // 2-bit copy (template 1). Standalone FLANN 1.9.2's knnSearch returned the
  // 1-bit copy in both slots, and this gave {0} (docs/testing.md).
  std::mt19937 rng(24);
  const cv::Mat f = testing::randomRows(rng, 1);
  FeatureMatching m = opts("lsh");
  m.lsh_multi_probe = 2;
  m.lsh_neighbours = 2;
  FeatureStore store(m);
  addNearCopies(store, f, rng);
  EXPECT_EQ(store.voteCandidates(testing::featureSet(f), 2, 10), (std::vector<uint32_t>{0, 1}));
}

TEST(FeatureStore, LshScoresAtLeastKCandidates) {
  // candidates 1 but k 3: the 3 most-voted templates are scored exactly.
  // Query: a1 a2 a3 b1 b2 c1 (6 rows). Template 0 holds a1..a3, template 1
  // b1 b2, template 2 c1, each padded to 6 rows with random ones:
  // d = 1 - m / sqrt(6 * 6) = 1 - 3/6, 1 - 2/6, 1 - 1/6.
  std::mt19937 rng(25);
  const cv::Mat a = testing::randomRows(rng, 3), b = testing::randomRows(rng, 2), c = testing::randomRows(rng, 1);
  FeatureMatching m = opts("lsh");
  m.candidates = 1;
  FeatureStore store(m);
  store.add(testing::featureSet(stack({a, testing::randomRows(rng, 3)})));
  store.add(testing::featureSet(stack({testing::randomRows(rng, 4), b})));
  store.add(testing::featureSet(stack({c, testing::randomRows(rng, 5)})));
  std::vector<Match> all;
  const auto top = store.bestLsh(testing::featureSet(stack({a, b, c})), 3, 3, &all);
  ASSERT_EQ(top.size(), 3u);
  EXPECT_EQ(all.size(), 3u);
  const double want[] = {0.5, 1.0 - 2.0 / 6, 1.0 - 1.0 / 6};
  for (uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(top[i].id, i);
    EXPECT_DOUBLE_EQ(top[i].error, want[i]);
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
    if (index == "lsh") {
      // Only the source shares features with the query (random features are
      // ~128 bits apart, beyond max_hamming 64): with end 70 nothing votes,
      // with end 71 the source is the first candidate.
      EXPECT_TRUE(store.voteCandidates(q, 70, 50).empty());
      EXPECT_EQ(store.voteCandidates(q, 71, 1), (std::vector<uint32_t>{70}));
    }
    EXPECT_TRUE(store.best(q, 0, 5).empty()) << index;
    EXPECT_EQ(store.best(q, 3, 5).size(), 3u) << index;
  }
}

TEST(FeatureStore, NearerIneligibleFeaturesDoNotCrowdOutEligibleOnes) {
  // One-sequence retrieval in small: the query's nearest stored features are
  // in the templates just before it (1-4, inside the gap, copies of f); the
  // eligible template 0 holds f with 3 bits flipped. Searching every
  // template and dropping the ineligible ones afterwards left nothing: f's 4
  // neighbours are the 4 exact copies. Only templates [0, end) are searched.
  std::mt19937 rng(26);
  const cv::Mat f = testing::randomRows(rng, 1);
  FeatureMatching m = opts("lsh");
  m.lsh_multi_probe = 3;  // 3 flipped bits are found in every table
  FeatureStore store(m);
  store.add(testing::featureSet(stack({flipBits(f, {5, 90, 201}), testing::randomRows(rng, 3)})));
  for (int t = 1; t <= 4; ++t) store.add(testing::featureSet(stack({testing::randomRows(rng, 3), f})));
  const FeatureSet q = testing::featureSet(f);
  EXPECT_EQ(store.voteCandidates(q, 5, 10), (std::vector<uint32_t>{1, 2, 3, 4}));  // all eligible: the copies
  EXPECT_EQ(store.voteCandidates(q, 1, 10), (std::vector<uint32_t>{0}));
  // One match between a 1-feature query and a 4-feature template:
  // d = 1 - 1 / sqrt(1 * 4) = 0.5.
  const auto top = store.best(q, 1, 1);
  ASSERT_EQ(top.size(), 1u);
  EXPECT_EQ(top[0].id, 0u);
  EXPECT_DOUBLE_EQ(top[0].error, 0.5);
}

TEST(FeatureStore, EligibleSearchEqualsAStoreOfTheEligibleTemplatesAlone) {
  // For any end, growing or shrinking: the LSH answer among [0, end) is the
  // one of a store that never saw the later templates (same seed, same
  // tables).
  const World w = makeWorld(80, 12);
  FeatureStore all(opts("lsh"));
  for (const auto& t : w.templates) all.add(t);
  for (uint32_t end : {71u, 35u, 80u, 8u, 64u}) {
    FeatureStore first(opts("lsh"));
    for (uint32_t t = 0; t < end; ++t) first.add(w.templates[t]);
    for (const FeatureSet& q : w.queries) {
      EXPECT_EQ(all.voteCandidates(q, end, 20), first.voteCandidates(q, end, 20)) << end;
      std::vector<Match> a_all, f_all;
      const auto a = all.bestLsh(q, end, 3, &a_all), f = first.bestLsh(q, end, 3, &f_all);
      ASSERT_EQ(a.size(), f.size()) << end;
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].id, f[i].id) << end;
        EXPECT_EQ(a[i].error, f[i].error) << end;
      }
      EXPECT_EQ(a_all.size(), f_all.size()) << end;
    }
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

TEST(FeatureStore, GeometricCheckLeavesOnlyTheCandidatesVerified) {
  // Template 0 is the query's 100 features, template 1 its first 90, both
  // at consistent positions. Exact distances 0 and 1 - 90 / sqrt(100 * 90)
  // = 0.051: with one candidate only template 0 is checked; template 1 is
  // unverified, distance 1, although its geometry would pass.
  std::mt19937 rng(6);
  FeatureSet a = testing::featureSet(testing::randomRows(rng, 100));
  std::uniform_real_distribution<float> pos(0, 300);
  for (auto& k : a.keypoints) k.pt = {pos(rng), pos(rng)};
  FeatureSet part;
  part.descriptors = a.descriptors.rowRange(0, 90).clone();
  part.keypoints.assign(a.keypoints.begin(), a.keypoints.begin() + 90);
  FeatureSet q = a;
  for (auto& k : q.keypoints) k.pt += cv::Point2f(5.f, 3.f);
  for (int candidates : {1, 2}) {
    FeatureMatching m = opts("brute_force");
    m.geometric_check = true;
    m.candidates = candidates;
    FeatureStore store(m);
    store.add(a);
    store.add(part);
    std::vector<Match> all;
    store.best(q, 2, 2, &all);
    ASSERT_EQ(all.size(), 2u);
    EXPECT_LT(all[0].error, 0.1) << candidates;
    if (candidates == 1) {
      EXPECT_EQ(all[1].error, 1.0);
    } else {
      EXPECT_LT(all[1].error, 0.2);  // checked: 90 consistent matches
    }
  }
}

}  // namespace
}  // namespace ratvision::matching
