#include "matching/store.h"

#include <algorithm>

#include "common/error.h"
#include "matching/feature_store.h"
#include "matching/template_store.h"

namespace ratvision::matching {

StorePath parseStorePath(const std::string& name) {
  if (name == "exact") return StorePath::kExact;
  if (name == "fast") return StorePath::kFast;
  throwConfig("store path '" + name + "' is not one of: exact, fast");
}

std::string toString(StorePath path) { return path == StorePath::kExact ? "exact" : "fast"; }

std::vector<Match> selectBest(std::vector<Match> all, size_t k) {
  auto less = [](const Match& a, const Match& b) {
    return a.error < b.error || (a.error == b.error && a.id < b.id);
  };
  k = std::min(k, all.size());
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end(), less);
  all.resize(k);
  return all;
}

std::unique_ptr<Store> createStore(const descriptors::Descriptor& descriptor, StorePath path) {
  const descriptors::Comparison c = descriptor.comparison();
  if (const auto* sad = std::get_if<descriptors::ShiftedSad>(&c)) {
    return std::make_unique<TemplateStore>(sad->rows, sad->cols, *sad, path);
  }
  return createFeatureStore(std::get<descriptors::FeatureMatching>(c));
}

}  // namespace ratvision::matching
