#pragma once

#include <memory>

#include "descriptors/descriptor.h"
#include "matching/store.h"

namespace ratvision::matching {

/// The store for binary feature sets (ORB).
std::unique_ptr<Store> createFeatureStore(const descriptors::FeatureMatching& options);

}  // namespace ratvision::matching
