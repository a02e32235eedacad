// selectBest (order, ties, k), the store-path names, and createStore's
// choice of store with the comparison's size and options carried over.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "matching/feature_store.h"
#include "matching/store.h"
#include "matching/template_store.h"

namespace ratvision::matching {
namespace {

TEST(SelectBest, AscendingErrorTiesToTheLowestIdWhateverTheInputOrder) {
  // Errors by id: 0:0.5 1:0.25 2:0.5 3:0.25 4:1 5:0.25. Sorted: 1, 3, 5 (0.25),
  // then 0, 2 (0.5), then 4.
  std::vector<Match> all;
  for (auto [id, e] : std::vector<std::pair<uint32_t, double>>{{0, 0.5}, {1, 0.25}, {2, 0.5}, {3, 0.25},
                                                               {4, 1.0}, {5, 0.25}})
    all.push_back({id, e, static_cast<int>(id)});
  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(all.begin(), all.end(), rng);
    std::vector<uint32_t> ids;
    for (const Match& m : selectBest(all, 5)) {
      ids.push_back(m.id);
      EXPECT_EQ(m.shift, static_cast<int>(m.id));  // the whole match travels
    }
    EXPECT_EQ(ids, (std::vector<uint32_t>{1, 3, 5, 0, 2}));
  }
  EXPECT_EQ(selectBest(all, 100).size(), 6u);  // k past the end: all of them
  EXPECT_TRUE(selectBest(all, 0).empty());
  EXPECT_TRUE(selectBest({}, 3).empty());
}

TEST(StorePath, NamesRoundTripAndUnknownIsAnError) {
  EXPECT_EQ(parseStorePath("exact"), StorePath::kExact);
  EXPECT_EQ(parseStorePath("fast"), StorePath::kFast);
  EXPECT_EQ(toString(StorePath::kExact), "exact");
  EXPECT_EQ(toString(StorePath::kFast), "fast");
  EXPECT_THROW(parseStorePath("Fast"), std::exception);
  EXPECT_THROW(parseStorePath(""), std::exception);
}

// A descriptor that only states its comparison.
class FixedComparison : public descriptors::Descriptor {
 public:
  explicit FixedComparison(descriptors::Comparison c) : c_(std::move(c)) {}
  std::string name() const override { return "fixed"; }
  Json options() const override { return Json::object(); }
  void checkImageSize(cv::Size) const override {}
  descriptors::DescriptorValue compute(const cv::Mat&) const override { return descriptors::DenseDescriptor{}; }
  descriptors::Comparison comparison() const override { return c_; }
  double matchThreshold() const override { return 0.1; }
  std::vector<std::string> matchingKeys() const override { return {}; }
  std::string thresholdKey() const override { return ""; }
  std::vector<descriptors::Stage> stages(const cv::Mat&) const override { return {}; }

 private:
  descriptors::Comparison c_;
};

TEST(CreateStore, DenseComparisonGivesATemplateStoreOfItsSize) {
  // 2 rows x 7 columns, shift 2: compared cells 2 * (7 - 4) = 6.
  descriptors::ShiftedSad sad;
  sad.shift = 2;
  sad.rows = 2;
  sad.cols = 7;
  for (StorePath path : {StorePath::kExact, StorePath::kFast}) {
    auto store = createStore(FixedComparison(sad), path);
    auto* t = dynamic_cast<TemplateStore*>(store.get());
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->path(), path);
    EXPECT_EQ(t->comparedCells(), 6);
    EXPECT_EQ(store->add(descriptors::DenseDescriptor{2, 7, std::vector<double>(14, 0.5)}), 0u);
    EXPECT_THROW(store->add(descriptors::DenseDescriptor{7, 2, std::vector<double>(14, 0.5)}), std::exception);
    EXPECT_EQ(store->size(), 1u);
  }
}

TEST(CreateStore, FeatureComparisonGivesAFeatureStoreWithItsOptions) {
  descriptors::FeatureMatching m;
  m.index = "brute_force";
  m.max_hamming = 17;
  auto store = createStore(FixedComparison(m), StorePath::kFast);
  auto* f = dynamic_cast<FeatureStore*>(store.get());
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->options().index, "brute_force");
  EXPECT_EQ(f->options().max_hamming, 17);
}

}  // namespace
}  // namespace ratvision::matching
