#include "matching/feature_store.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/options.h"
#include "matching/feature_matching.h"
#include "matching/flann_lsh.h"

namespace ratvision::matching {
namespace {

const descriptors::FeatureSet& featureSet(const descriptors::DescriptorValue& value) {
  const auto* f = std::get_if<descriptors::FeatureSet>(&value);
  if (!f) throwInput("feature store: got a dense descriptor, expected a feature set");
  return *f;
}

std::vector<cv::Point2f> points(const descriptors::FeatureSet& set) {
  std::vector<cv::Point2f> p;
  p.reserve(set.keypoints.size());
  for (const cv::KeyPoint& k : set.keypoints) p.push_back(k.pt);
  return p;
}

bool lessMatch(const Match& a, const Match& b) { return a.error < b.error || (a.error == b.error && a.id < b.id); }

}  // namespace

FeatureStore::FeatureStore(const descriptors::FeatureMatching& options) : options_(options) {
  options_.check("feature store");
  // The tables are made here, seeded, on the thread that makes the store.
  lsh_ = std::make_unique<FlannLsh>(
      LshParams{options_.lsh_tables, options_.lsh_key_bits, options_.lsh_multi_probe, options_.lsh_seed});
}

FeatureStore::~FeatureStore() = default;

uint32_t FeatureStore::add(const descriptors::DescriptorValue& value) { return add(featureSet(value)); }

uint32_t FeatureStore::add(const descriptors::FeatureSet& set) {
  if (!set.descriptors.empty() && (set.descriptors.type() != CV_8UC1 || set.descriptors.cols != 32))
    throwInput("feature store: descriptors must be N x 32 CV_8U");
  const auto id = static_cast<uint32_t>(templates_.size());
  Template t;
  t.descriptors = set.descriptors.empty() ? cv::Mat(0, 32, CV_8UC1) : set.descriptors.clone();
  t.points = points(set);
  const auto n = static_cast<size_t>(t.descriptors.rows);
  if (options_.index == "lsh" && n > 0) lsh_->add(t.descriptors.ptr<uint8_t>(), n);
  feature_template_.insert(feature_template_.end(), n, id);
  features_before_.push_back(feature_template_.size());
  templates_.push_back(std::move(t));
  return id;
}

size_t FeatureStore::countMatches(const descriptors::FeatureSet& query, uint32_t id) const {
  return matchFeatures(query.descriptors, templates_.at(id).descriptors, options_).size();
}

double FeatureStore::distance(const descriptors::FeatureSet& query, uint32_t id) const {
  return featureDistance(countMatches(query, id), static_cast<size_t>(query.descriptors.rows),
                         static_cast<size_t>(templates_.at(id).descriptors.rows));
}

std::vector<Match> FeatureStore::finish(const descriptors::FeatureSet& query, std::vector<Match> scored,
                                        uint32_t end, size_t k, std::vector<Match>* all) const {
  if (options_.geometric_check) {
    std::vector<Match> ranked = selectBest(scored, static_cast<size_t>(options_.candidates));
    const std::vector<cv::Point2f> qp = points(query);
    for (Match& s : scored) {
      const bool checked =
          std::any_of(ranked.begin(), ranked.end(), [&](const Match& r) { return r.id == s.id; });
      if (!checked || s.error >= 1.0) {
        s.error = 1.0;
        continue;
      }
      const Template& t = templates_[s.id];
      const auto matches = matchFeatures(query.descriptors, t.descriptors, options_);
      s.error = featureDistance(geometricInliers(qp, t.points, matches, options_.ransac_threshold),
                                static_cast<size_t>(query.descriptors.rows), static_cast<size_t>(t.descriptors.rows));
    }
  }
  std::sort(scored.begin(), scored.end(), [](const Match& a, const Match& b) { return a.id < b.id; });
  std::vector<Match> top = selectBest(scored, k);
  // Pad with the lowest unscored ids at the worst distance (only LSH leaves
  // templates unscored).
  const size_t want = std::min<size_t>(k, end);
  for (uint32_t id = 0, s = 0; id < end && top.size() < want; ++id) {
    while (s < scored.size() && scored[s].id < id) ++s;
    if (s < scored.size() && scored[s].id == id) continue;
    top.push_back({id, 1.0, 0});
  }
  std::sort(top.begin(), top.end(), lessMatch);
  if (all) *all = std::move(scored);
  return top;
}

std::vector<Match> FeatureStore::bestBruteForce(const descriptors::FeatureSet& query, uint32_t end, size_t k,
                                                std::vector<Match>* all) const {
  end = std::min<uint32_t>(end, static_cast<uint32_t>(templates_.size()));
  std::vector<Match> scored(end);
  for (uint32_t id = 0; id < end; ++id) scored[id] = {id, distance(query, id), 0};
  return finish(query, std::move(scored), end, k, all);
}

std::vector<uint32_t> FeatureStore::voteCandidates(const descriptors::FeatureSet& query, uint32_t end,
                                                   size_t count) const {
  end = std::min<uint32_t>(end, static_cast<uint32_t>(templates_.size()));
  if (query.descriptors.empty() || end == 0 || lsh_->size() == 0) return {};
  if (query.descriptors.type() != CV_8UC1 || query.descriptors.cols != 32 || !query.descriptors.isContinuous())
    throwInput("feature store: query descriptors must be continuous N x 32 CV_8U");
  // Only the features of templates [0, end) are searched: the neighbours are
  // those of an index holding the eligible templates alone.
  const std::vector<std::vector<LshNeighbour>> neighbours =
      lsh_->knn(query.descriptors.ptr<uint8_t>(), static_cast<size_t>(query.descriptors.rows),
                static_cast<size_t>(options_.lsh_neighbours), features_before_[end]);
  std::vector<uint32_t> votes(end, 0), last_voter(end, UINT32_MAX), voted;
  for (size_t q = 0; q < neighbours.size(); ++q) {
    for (const LshNeighbour& n : neighbours[q]) {
      if (n.distance > options_.max_hamming) break;  // nearest first: the rest are further
      const uint32_t t = feature_template_[n.id];
      if (last_voter[t] == q) continue;  // this feature already voted for t
      last_voter[t] = static_cast<uint32_t>(q);
      if (votes[t]++ == 0) voted.push_back(t);
    }
  }
  count = std::min(count, voted.size());
  std::partial_sort(voted.begin(), voted.begin() + static_cast<std::ptrdiff_t>(count), voted.end(),
                    [&](uint32_t a, uint32_t b) { return votes[a] > votes[b] || (votes[a] == votes[b] && a < b); });
  voted.resize(count);
  return voted;
}

std::vector<Match> FeatureStore::bestLsh(const descriptors::FeatureSet& query, uint32_t end, size_t k,
                                         std::vector<Match>* all) const {
  if (options_.index != "lsh") throwConfig("feature store: bestLsh() needs index 'lsh'");
  end = std::min<uint32_t>(end, static_cast<uint32_t>(templates_.size()));
  const size_t count = std::max<size_t>(static_cast<size_t>(options_.candidates), k);
  std::vector<Match> scored;
  for (uint32_t id : voteCandidates(query, end, count)) scored.push_back({id, distance(query, id), 0});
  return finish(query, std::move(scored), end, k, all);
}

std::vector<Match> FeatureStore::best(const descriptors::DescriptorValue& query, uint32_t end, size_t k,
                                      std::vector<Match>* all) const {
  const descriptors::FeatureSet& q = featureSet(query);
  return options_.index == "lsh" ? bestLsh(q, end, k, all) : bestBruteForce(q, end, k, all);
}

std::optional<Match> FeatureStore::bestForLearning(const descriptors::DescriptorValue& query,
                                                   double /*threshold*/) const {
  if (templates_.empty()) return std::nullopt;
  const std::vector<Match> top = best(query, static_cast<uint32_t>(templates_.size()), 1);
  if (top.empty()) return std::nullopt;
  return top.front();
}

std::unique_ptr<Store> createFeatureStore(const descriptors::FeatureMatching& options) {
  return std::make_unique<FeatureStore>(options);
}

}  // namespace ratvision::matching
