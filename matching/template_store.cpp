#include "matching/template_store.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/error.h"
#include "matching/sad_kernels.h"

namespace ratvision::matching {
namespace {
constexpr double kMeanGateEpsilon = 0.005;  // OpenRatSLAM's slack on the mean gate
constexpr size_t kPadding = 32;             // the AVX2 kernel reads past a run's end
}  // namespace

TemplateStore::TemplateStore(int rows, int cols, const descriptors::ShiftedSad& comparison,
                             StorePath path)
    : rows_(rows), cols_(cols), cmp_(comparison), path_(path), avx2_(cpuHasAvx2()) {
  if (rows < 1 || cols < 1) throwConfig("template store: template size must be positive");
  if (cmp_.step < 1) throwConfig("template store: step must be >= 1");
  if (cmp_.panoramic) {
    num_offsets_ = (cols_ - 1) / cmp_.step + 1;
    compared_cells_ = rows_ * cols_;
    block_bytes_ = 2 * static_cast<size_t>(rows_) * cols_;  // doubled: circular shifts are runs
  } else {
    if (cols_ - 2 * cmp_.shift < 1) throwConfig("template store: shift leaves no columns to compare");
    num_offsets_ = 2 * cmp_.shift / cmp_.step + 1;
    compared_cells_ = rows_ * (cols_ - 2 * cmp_.shift);
    block_bytes_ = static_cast<size_t>(rows_) * cols_;
  }
  quant_scale_ = 255.0 / cmp_.value_max;
  if (path_ == StorePath::kFast) bytes_.resize(kPadding, 0);
}

PreparedQuery TemplateStore::prepare(const descriptors::DenseDescriptor& d) const {
  if (d.rows != rows_ || d.cols != cols_)
    throwConfig("template store: descriptor of " + std::to_string(d.cols) + "x" + std::to_string(d.rows) +
                " cells does not fit a store of " + std::to_string(cols_) + "x" + std::to_string(rows_));
  PreparedQuery q;
  double sum = 0;
  for (double v : d.values) sum += v;
  q.mean = sum / static_cast<double>(d.values.size());
  if (path_ == StorePath::kExact) {
    q.values = d.values;
    return q;
  }
  const int first_col = cmp_.panoramic ? 0 : cmp_.shift;
  const int ncols = cmp_.panoramic ? cols_ : cols_ - 2 * cmp_.shift;
  q.bytes.assign(static_cast<size_t>(ncols) * rows_ + kPadding, 0);
  size_t i = 0;
  for (int x = first_col; x < first_col + ncols; ++x)
    for (int y = 0; y < rows_; ++y) {
      double v = std::clamp(d.values[static_cast<size_t>(y) * cols_ + x] * quant_scale_, 0.0, 255.0);
      q.bytes[i++] = static_cast<uint8_t>(std::lround(v));
    }
  return q;
}

uint32_t TemplateStore::add(const descriptors::DenseDescriptor& d) {
  PreparedQuery q = prepare(d);
  means_.push_back(q.mean);
  if (path_ == StorePath::kExact) {
    values_.insert(values_.end(), d.values.begin(), d.values.end());
  } else {
    // Column-major block (twice over for panoramic), then keep the padding last.
    bytes_.resize(bytes_.size() - kPadding);
    const int reps = cmp_.panoramic ? 2 : 1;
    for (int r = 0; r < reps; ++r)
      for (int x = 0; x < cols_; ++x)
        for (int y = 0; y < rows_; ++y) {
          double v = std::clamp(d.values[static_cast<size_t>(y) * cols_ + x] * quant_scale_, 0.0, 255.0);
          bytes_.push_back(static_cast<uint8_t>(std::lround(v)));
        }
    bytes_.resize(bytes_.size() + kPadding, 0);
  }
  return static_cast<uint32_t>(means_.size() - 1);
}

bool TemplateStore::compareExactSum(const PreparedQuery& q, uint32_t id, double& min_sum,
                                    int& min_offset) const {
  // Sums in OpenRatSLAM's order (row by row) so the doubles agree to the
  // bit; an offset replaces the incumbent only when strictly better, and a
  // sum already above it stops early (it cannot win).
  const double* cur = q.values.data();
  const double* tpl = values_.data() + static_cast<size_t>(id) * rows_ * cols_;
  const int X = cols_;
  bool improved = false;
  for (int oi = 0; oi < num_offsets_; ++oi) {
    const int o = oi * cmp_.step;
    double s = 0;
    if (cmp_.panoramic) {
      for (int y = 0; y < rows_ && !(s > min_sum); ++y)
        for (int j = 0; j < X - o; ++j) s += std::abs(cur[y * X + j] - tpl[y * X + o + j]);
      for (int y = 0; y < rows_ && !(s > min_sum); ++y)
        for (int j = 0; j < o; ++j) s += std::abs(cur[y * X + X - o + j] - tpl[y * X + j]);
    } else {
      const int n = X - 2 * cmp_.shift;
      for (int y = 0; y < rows_ && !(s > min_sum); ++y)
        for (int j = 0; j < n; ++j) s += std::abs(cur[y * X + cmp_.shift + j] - tpl[y * X + o + j]);
    }
    if (s < min_sum) {
      min_sum = s;
      min_offset = o;
      improved = true;
    }
  }
  return improved;
}

Match TemplateStore::exactMatch(uint32_t id, double sum, int offset) const {
  Match m;
  m.id = id;
  m.error = cmp_.total ? sum : sum / compared_cells_;
  m.shift = cmp_.panoramic ? offset : offset - cmp_.shift;
  return m;
}

Match TemplateStore::compareExact(const PreparedQuery& q, uint32_t id) const {
  double sum = std::numeric_limits<double>::infinity();
  int offset = 0;
  compareExactSum(q, id, sum, offset);
  return exactMatch(id, sum, offset);
}

void TemplateStore::compareFast(const PreparedQuery& q, uint32_t begin, uint32_t end, Match* out) const {
  const size_t count = end - begin;
  std::vector<uint32_t> sums(count);
  std::vector<int32_t> offsets(count);
  SadBatch b;
  b.query = q.bytes.data();
  b.templates = bytes_.data() + static_cast<size_t>(begin) * block_bytes_;
  b.stride = block_bytes_;
  b.num_offsets = num_offsets_;
  b.offset_bytes = cmp_.step * rows_;
  b.length = compared_cells_;
  if (avx2_) {
    sadBestAvx2(b, count, sums.data(), offsets.data());
  } else {
    sadBestScalar(b, count, sums.data(), offsets.data());
  }
  const double to_error = 1.0 / (quant_scale_ * (cmp_.total ? 1 : compared_cells_));
  for (size_t i = 0; i < count; ++i) {
    const int o = offsets[i] * cmp_.step;
    out[i].id = static_cast<uint32_t>(begin + i);
    out[i].error = sums[i] * to_error;
    out[i].shift = cmp_.panoramic ? o : o - cmp_.shift;
  }
}

Match TemplateStore::compare(const PreparedQuery& q, uint32_t id) const {
  if (id >= size()) throwConfig("template store: no template " + std::to_string(id));
  if (path_ == StorePath::kExact) return compareExact(q, id);
  Match m;
  compareFast(q, id, id + 1, &m);
  return m;
}

std::vector<Match> TemplateStore::compareAll(const PreparedQuery& q, uint32_t end) const {
  end = std::min<uint32_t>(end, static_cast<uint32_t>(size()));
  std::vector<Match> out(end);
  if (path_ == StorePath::kFast) {
    if (end > 0) compareFast(q, 0, end, out.data());
  } else {
    for (uint32_t id = 0; id < end; ++id)
      out[id] = compareExact(q, id);
  }
  return out;
}

std::vector<Match> TemplateStore::best(const PreparedQuery& q, uint32_t end, size_t k) const {
  return selectBest(compareAll(q, end), k);
}

std::optional<Match> TemplateStore::bestGated(const PreparedQuery& q, double threshold) const {
  auto gated = [&](uint32_t id) {
    return cmp_.mean_gate && std::abs(q.mean - means_[id]) > threshold + kMeanGateEpsilon;
  };
  std::optional<Match> best;
  if (path_ == StorePath::kFast) {
    // One SIMD batch over the whole store is cheaper than a call per
    // template; the gated-out errors are simply not considered.
    for (const Match& m : compareAll(q, static_cast<uint32_t>(size()))) {
      if (!gated(m.id) && (!best || m.error < best->error)) best = m;
    }
    return best;
  }
  double min_sum = std::numeric_limits<double>::infinity();
  int min_offset = 0;
  for (uint32_t id = 0; id < size(); ++id) {
    if (!gated(id) && compareExactSum(q, id, min_sum, min_offset)) best = exactMatch(id, min_sum, min_offset);
  }
  return best;
}

uint32_t TemplateStore::add(const descriptors::DescriptorValue& value) {
  return add(std::get<descriptors::DenseDescriptor>(value));
}

std::vector<Match> TemplateStore::best(const descriptors::DescriptorValue& query, uint32_t end,
                                       size_t k, std::vector<Match>* all) const {
  std::vector<Match> errors = compareAll(prepare(std::get<descriptors::DenseDescriptor>(query)), end);
  if (all) *all = errors;
  return selectBest(std::move(errors), k);
}

std::optional<Match> TemplateStore::bestForLearning(const descriptors::DescriptorValue& query,
                                                    double threshold) const {
  return bestGated(prepare(std::get<descriptors::DenseDescriptor>(query)), threshold);
}

double TemplateStore::shiftToRadians(int shift) const {
  if (!cmp_.panoramic) return 0.0;
  double r = static_cast<double>(shift) / cols_ * 2.0 * std::numbers::pi;
  if (r > std::numbers::pi) r -= 2.0 * std::numbers::pi;
  return r;
}

}  // namespace ratvision::matching
