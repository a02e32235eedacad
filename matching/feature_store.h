#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "descriptors/descriptor.h"
#include "matching/store.h"

namespace ratvision::matching {

class FlannLsh;

/// Templates of binary features (ORB), compared by counting accepted Hamming
/// matches (matching/feature_matching.h); the error of a match is the
/// distance d = 1 - m / sqrt(n_q * n_t) in [0, 1] (1 for an empty set).
///
/// Search ("index"):
///  - "brute_force": the exact distance to every eligible template.
///  - "lsh": every stored feature is in one LSH index (matching/flann_lsh.h:
///    OpenCV's FLANN hash tables, seeded by `lsh_seed`; new templates are
///    added incrementally). Only the features of templates [0, end) are
///    searched: each query feature's `lsh_neighbours` nearest distinct
///    stored features among them, within max_hamming, vote, once per
///    template; the max(candidates, k) most-voted templates (ties: lowest
///    id) get the exact distance.
/// With `geometric_check`, the `candidates` best by exact distance are
/// re-scored with m = RANSAC fundamental-matrix inliers; every other template
/// then counts as unverified, distance 1.
class FeatureStore : public Store {
 public:
  explicit FeatureStore(const descriptors::FeatureMatching& options);
  ~FeatureStore() override;

  uint32_t add(const descriptors::DescriptorValue& value) override;
  uint32_t add(const descriptors::FeatureSet& set);
  size_t size() const override { return templates_.size(); }
  /// The k best among [0, end) by the configured index; `all` receives the
  /// distances computed (every eligible template for brute force, the
  /// scored candidates for LSH), in id order. When LSH scores fewer than k
  /// templates the rest of the k are the lowest unscored ids at distance 1.
  std::vector<Match> best(const descriptors::DescriptorValue& query, uint32_t end, size_t k,
                          std::vector<Match>* all = nullptr) const override;
  /// The best of all templates (no gate); nullopt for an empty store.
  std::optional<Match> bestForLearning(const descriptors::DescriptorValue& query,
                                       double threshold) const override;

  /// Both searches, whatever `index` says (for measuring one against the other).
  std::vector<Match> bestBruteForce(const descriptors::FeatureSet& query, uint32_t end, size_t k,
                                    std::vector<Match>* all = nullptr) const;
  std::vector<Match> bestLsh(const descriptors::FeatureSet& query, uint32_t end, size_t k,
                             std::vector<Match>* all = nullptr) const;
  /// LSH voting alone: up to `count` templates among [0, end), most votes
  /// first (ties: lowest id).
  std::vector<uint32_t> voteCandidates(const descriptors::FeatureSet& query, uint32_t end, size_t count) const;
  /// Exact match count and distance of template `id` (no geometric check).
  size_t countMatches(const descriptors::FeatureSet& query, uint32_t id) const;
  double distance(const descriptors::FeatureSet& query, uint32_t id) const;
  /// Total stored features.
  size_t numFeatures() const { return feature_template_.size(); }
  const descriptors::FeatureMatching& options() const { return options_; }

 private:
  struct Template {
    cv::Mat descriptors;              // N x 32 CV_8U, owned
    std::vector<cv::Point2f> points;  // keypoint positions, pixels
  };
  std::vector<Match> finish(const descriptors::FeatureSet& query, std::vector<Match> scored, uint32_t end,
                            size_t k, std::vector<Match>* all) const;

  descriptors::FeatureMatching options_;
  std::vector<Template> templates_;
  std::vector<uint32_t> feature_template_;  // template id of each stored feature, in LSH point order
  std::vector<size_t> features_before_{0};  // stored features of templates [0, t), for t = 0..size()
  std::unique_ptr<FlannLsh> lsh_;
};

/// The store for binary feature sets (ORB).
std::unique_ptr<Store> createFeatureStore(const descriptors::FeatureMatching& options);

}  // namespace ratvision::matching
