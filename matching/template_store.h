#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "descriptors/descriptor.h"
#include "matching/match.h"
#include "matching/sad_kernels.h"
#include "matching/store.h"

namespace ratvision::matching {

/// A query prepared once for comparisons against a store.
struct PreparedQuery {
  std::vector<double> values;  // row-major cells
  std::vector<uint8_t> bytes;  // all columns, column-major, 8-bit, padded (the scan's)
  double mean = 0.0;           // mean of all cells
  double residual = 0.0;       // quantisation bound, byte units per compared cell
};

/// How often the fast path had to re-score templates exactly.
struct FastPathStats {
  uint64_t scanned = 0;   // templates bounded by the 8-bit scan
  uint64_t rescored = 0;  // of those, re-scored with the exact formula
};

/// RatSLAM's visual templates (local view cells) in one contiguous buffer.
///
/// Comparison, the shifted sum of absolute differences: for a
/// non-panoramic template of X columns and Y rows, the central X - 2s
/// columns of the query are compared with the stored template at column
/// offsets 0..2s in steps of `step`; the error is the mean absolute
/// difference per compared cell. With `full_overlap` each shift compares
/// the whole overlap (X - |shift| columns) and the error is the lowest mean
/// over the shifts. A panoramic template is compared at every circular
/// shift. With `total` (and shift 0) the error is the plain L1 distance.
///
/// Every answer is the exact one: sums of doubles in OpenRatSLAM's order
/// (row by row), templates ranked by that sum (by the mean with
/// `full_overlap`), ties to the lowest id and then the lowest offset. The
/// fast path gets there sooner: an 8-bit SIMD scan bounds every template's
/// exact error (each cell's rounding error is known), and only templates
/// whose bound could change the answer are re-scored exactly.
class TemplateStore : public Store {
 public:
  /// `kernel`: the fast path's SIMD kernel; the fastest the CPU runs by default.
  TemplateStore(int rows, int cols, const descriptors::ShiftedSad& comparison, StorePath path,
                std::optional<SadKernel> kernel = std::nullopt);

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
  SadKernel kernel() const { return kernel_; }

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
  /// Cells compared at one offset (the error's denominator; at shift 0 with
  /// `full_overlap`).
  int comparedCells() const { return compared_cells_; }
  /// Offsets compared per template.
  int numOffsets() const { return num_offsets_; }
  /// The 8-bit scan's bounds on the exact error of every template [0, end):
  /// lo <= compare(q, id).error <= hi (either path; the fast path decides
  /// with them).
  struct ErrorBound {
    double lo, hi;
  };
  std::vector<ErrorBound> errorBounds(const PreparedQuery& q, uint32_t end) const;
  /// Fast path: templates scanned and re-scored so far.
  FastPathStats stats() const { return {scanned_.n.load(), rescored_.n.load()}; }

 private:
  struct Scored {    // an exact comparison
    uint32_t id;
    double key;      // ranking key: the sum (the mean with full_overlap)
    int offset;      // offset index
  };
  struct Bound {     // the 8-bit scan's bound on a template's exact key
    uint32_t id;
    double lo, hi;
    double scan;     // the 8-bit key itself
    int offset;      // its offset index
  };

  std::vector<uint8_t> quantise(const std::vector<double>& values, bool as_query, double* residual) const;
  Scored scoreExact(const PreparedQuery& q, uint32_t id, double cap) const;
  Match toMatch(const Scored& s) const;
  void scan(const PreparedQuery& q, uint32_t end, const std::function<bool(uint32_t)>& skip, size_t keep,
            std::vector<Bound>& out) const;
  std::vector<Scored> bestScored(const PreparedQuery& q, uint32_t end, size_t k,
                                 const std::function<bool(uint32_t)>& skip,
                                 std::vector<Match>* scan_errors = nullptr) const;

  int rows_, cols_;
  descriptors::ShiftedSad cmp_;
  StorePath path_;
  SadKernel kernel_;
  int num_offsets_;
  int compared_cells_;
  double quant_scale_;          // byte value per unit of cell value
  size_t block_bytes_;          // bytes per 8-bit template block
  std::vector<double> values_;  // all templates, row-major, back to back
  std::vector<uint8_t> bytes_;  // all templates, 8-bit, column-major (+32 padding)
  std::vector<double> residuals_;  // per template, byte units per compared cell
  double max_residual_ = 0.0;      // the largest of residuals_
  std::vector<double> means_;
  // Const queries may run on several threads; copies of the store copy the counts.
  struct Counter {
    std::atomic<uint64_t> n{0};
    Counter() = default;
    Counter(const Counter& o) : n(o.n.load()) {}
    Counter& operator=(const Counter& o) {
      n = o.n.load();
      return *this;
    }
  };
  mutable Counter scanned_, rescored_;
};

}  // namespace ratvision::matching
