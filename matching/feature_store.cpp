// Placeholder until the feature store lands.
#include "matching/feature_store.h"

#include "common/error.h"

namespace ratvision::matching {

std::unique_ptr<Store> createFeatureStore(const descriptors::FeatureMatching& /*options*/) {
  throwConfig("the feature store is not implemented yet");
}

}  // namespace ratvision::matching
