#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "descriptors/descriptor.h"
#include "matching/match.h"
#include "matching/store.h"

namespace ratvision::matching {

/// A query prepared once for comparisons against a store.
struct PreparedQuery {
  std::vector<double> values;  // row-major cells (exact path)
  std::vector<uint8_t> bytes;  // compared run, column-major, padded (fast path)
  double mean = 0.0;           // mean of all cells
};

/// RatSLAM's visual templates (local view cells) in one contiguous buffer.
///
/// Comparison, the shifted sum of absolute differences: for a
/// non-panoramic template of X columns and Y rows, the central X - 2s
/// columns of the query are compared with the stored template at column
/// offsets 0..2s in steps of `step`; the error is the mean absolute
/// difference per compared cell. A panoramic template is compared at every
/// circular shift. Ties go to the lowest template id, then the lowest offset.
/// With `total` (and shift 0) the error is the plain L1 distance.
class TemplateStore : public Store {
 public:
  TemplateStore(int rows, int cols, const descriptors::ShiftedSad& comparison, StorePath path);

  PreparedQuery prepare(const descriptors::DenseDescriptor& d) const;
  /// Stores a template and returns its id (ids count from 0).
  uint32_t add(const descriptors::DenseDescriptor& d);
  uint32_t add(const descriptors::DescriptorValue& value) override;
  size_t size() const override { return means_.size(); }
  std::vector<Match> best(const descriptors::DescriptorValue& query, uint32_t end, size_t k,
                          std::vector<Match>* all = nullptr) const override;
  std::optional<Match> bestForLearning(const descriptors::DescriptorValue& query,
                                       double threshold) const override;
  StorePath path() const { return path_; }

  /// Best shift and error of template `id` against the query.
  Match compare(const PreparedQuery& q, uint32_t id) const;
  /// The k best of templates [0, end), ascending error (ties: lowest id).
  std::vector<Match> best(const PreparedQuery& q, uint32_t end, size_t k) const;
  /// Errors of every template [0, end) against the query, in id order.
  std::vector<Match> compareAll(const PreparedQuery& q, uint32_t end) const;
  /// Learning mode: the best template among those whose mean differs from
  /// the query's by at most threshold + 0.005 (OpenRatSLAM's mean gate, when
  /// the comparison has it); nullopt when none passes the gate.
  std::optional<Match> bestGated(const PreparedQuery& q, double threshold) const;

  /// Relative rotation of a panoramic match, radians in (-pi, pi].
  double shiftToRadians(int shift) const;
  /// Cells compared at one offset (the error's denominator).
  int comparedCells() const { return compared_cells_; }

 private:
  void compareFast(const PreparedQuery& q, uint32_t begin, uint32_t end, Match* out) const;
  bool compareExactSum(const PreparedQuery& q, uint32_t id, double& min_sum, int& min_offset) const;
  Match exactMatch(uint32_t id, double sum, int offset) const;
  Match compareExact(const PreparedQuery& q, uint32_t id) const;

  int rows_, cols_;
  descriptors::ShiftedSad cmp_;
  StorePath path_;
  int num_offsets_;
  int compared_cells_;
  double quant_scale_;          // byte value per unit of cell value
  size_t block_bytes_;          // fast path: bytes per template block
  std::vector<double> values_;  // exact path: all templates, row-major, back to back
  std::vector<uint8_t> bytes_;  // fast path: all templates, column-major (+32 padding)
  std::vector<double> means_;
  bool avx2_;
};

}  // namespace ratvision::matching
