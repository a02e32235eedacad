#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "descriptors/descriptor.h"
#include "matching/match.h"

namespace ratvision::matching {

/// Which implementation compares dense templates; both follow one formula.
enum class StorePath {
  kExact,  // doubles, in OpenRatSLAM's summation order
  kFast,   // 8-bit quantised templates, AVX2 when the CPU has it
};
StorePath parseStorePath(const std::string& name);  // "exact" or "fast"
std::string toString(StorePath path);

/// The k lowest-error matches, ascending (ties: lowest id).
std::vector<Match> selectBest(std::vector<Match> all, size_t k);

/// A template store: descriptors kept in the store's own memory, compared
/// the way their descriptor asks. Learning (local view cells) and retrieval
/// (every frame an entry) are two ways to drive it.
class Store {
 public:
  virtual ~Store() = default;
  /// Stores a descriptor and returns its id (ids count from 0).
  virtual uint32_t add(const descriptors::DescriptorValue& value) = 0;
  virtual size_t size() const = 0;
  /// Retrieval: the k best entries among [0, end), ascending error (ties:
  /// lowest id). When `all` is given it receives distances for display (the
  /// distance matrix), in id order: for dense templates the 8-bit scan's
  /// error of every entry (within one 8-bit step per cell of the exact one,
  /// and the same on both store paths), for feature sets the distances
  /// computed on the way. Decisions use only the returned k best.
  virtual std::vector<Match> best(const descriptors::DescriptorValue& query, uint32_t end, size_t k,
                                  std::vector<Match>* all = nullptr) const = 0;
  /// Learning: the best stored template under the store's learning rules
  /// (OpenRatSLAM's mean gate for shifted SAD); nullopt when none qualifies.
  virtual std::optional<Match> bestForLearning(const descriptors::DescriptorValue& query,
                                               double threshold) const = 0;
};

/// The store for a descriptor's comparison: the shifted-SAD template store
/// for dense descriptors, the feature store for feature sets.
std::unique_ptr<Store> createStore(const descriptors::Descriptor& descriptor, StorePath path);

}  // namespace ratvision::matching
