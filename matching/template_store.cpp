#include "matching/template_store.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/error.h"

namespace ratvision::matching {
namespace {
constexpr double kMeanGateEpsilon = 0.005;  // OpenRatSLAM's slack on the mean gate
constexpr size_t kPadding = 32;             // the AVX2 kernel reads past a run's end
constexpr double kInf = std::numeric_limits<double>::infinity();
// Added to the quantisation bound, byte units per compared cell: covers the
// rounding of the double sums and of the bound itself, which is smaller by
// many orders of magnitude.
constexpr double kBoundSlack = 0.01;
constexpr uint32_t kScanChunk = 4096;  // templates per kernel call

// The exact sums of |cur - tpl| over the central X - 2s columns, row by row,
// at W neighbouring offsets of step 1 (tpl points at the first), into out.
template <int W>
void centralSums(const double* cur, const double* tpl, int X, int rows, int shift, double* out) {
  double a[W] = {};
  const int n = X - 2 * shift;
  for (int y = 0; y < rows; ++y) {
    const double* c = cur + y * X + shift;
    const double* t = tpl + y * X;
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < W; ++k) a[k] += std::abs(c[j] - t[j + k]);
  }
  for (int k = 0; k < W; ++k) out[k] = a[k];
}

// Ranking of exact comparisons: the key, then the lowest id.
template <class T>
bool rankedBefore(const T& a, const T& b) {
  return a.key < b.key || (a.key == b.key && a.id < b.id);
}
}  // namespace

TemplateStore::TemplateStore(int rows, int cols, const descriptors::ShiftedSad& comparison,
                             StorePath path, std::optional<SadKernel> kernel)
    : rows_(rows), cols_(cols), cmp_(comparison), path_(path), kernel_(kernel.value_or(fastestSadKernel())) {
  if (rows < 1 || cols < 1) throwConfig("template store: template size must be positive");
  if (cmp_.step < 1) throwConfig("template store: step must be >= 1");
  if (!cpuSupports(kernel_)) throwConfig("template store: this CPU has no " + toString(kernel_) + " kernel");
  if (cmp_.full_overlap && (cmp_.panoramic || cmp_.total))
    throwConfig("template store: full overlap applies to non-panoramic mean errors only");
  if (cmp_.panoramic) {
    num_offsets_ = (cols_ - 1) / cmp_.step + 1;
    compared_cells_ = rows_ * cols_;
    block_bytes_ = 2 * static_cast<size_t>(rows_) * cols_;  // doubled: circular shifts are runs
  } else {
    if (cols_ - 2 * cmp_.shift < 1) throwConfig("template store: shift leaves no columns to compare");
    num_offsets_ = 2 * cmp_.shift / cmp_.step + 1;
    compared_cells_ = rows_ * (cmp_.full_overlap ? cols_ : cols_ - 2 * cmp_.shift);
    block_bytes_ = static_cast<size_t>(rows_) * cols_;
  }
  quant_scale_ = 255.0 / cmp_.value_max;
  bytes_.resize(kPadding, 0);
}

// The cells in column-major order as bytes on the store's scale. `residual`
// receives the bound on the rounding error per compared cell, the largest
// over the offsets: |byte - value * scale| summed over the cells that an
// offset compares (the query's or the template's, as `as_query` says),
// divided by their number. A value that is not finite makes it infinite, so
// that such a template is always re-scored.
std::vector<uint8_t> TemplateStore::quantise(const std::vector<double>& values, bool as_query,
                                             double* residual) const {
  std::vector<uint8_t> bytes(values.size());
  std::vector<double> col_residual(cols_, 0.0);
  size_t i = 0;
  for (int x = 0; x < cols_; ++x)
    for (int y = 0; y < rows_; ++y) {
      const double v = values[static_cast<size_t>(y) * cols_ + x] * quant_scale_;
      if (!std::isfinite(v)) {
        bytes[i++] = 0;
        col_residual[x] = kInf;
        continue;
      }
      const double b = std::round(std::clamp(v, 0.0, 255.0));
      bytes[i++] = static_cast<uint8_t>(b);
      col_residual[x] += std::abs(b - v);
    }
  auto perCell = [&](int first, int count) {
    double s = 0;
    for (int x = first; x < first + count; ++x) s += col_residual[x];
    return s / (static_cast<double>(count) * rows_);
  };
  double worst = 0;
  for (int oi = 0; oi < num_offsets_; ++oi) {
    const int o = oi * cmp_.step;
    if (cmp_.panoramic) {
      worst = perCell(0, cols_);  // every cell at every offset
    } else if (cmp_.full_overlap) {
      const int sh = o - cmp_.shift;  // template column = query column + sh
      worst = std::max(worst, perCell(std::max(0, as_query ? -sh : sh), cols_ - std::abs(sh)));
    } else {
      worst = std::max(worst, perCell(as_query ? cmp_.shift : o, cols_ - 2 * cmp_.shift));
    }
  }
  *residual = worst;
  return bytes;
}

PreparedQuery TemplateStore::prepare(const descriptors::DenseDescriptor& d) const {
  if (d.rows != rows_ || d.cols != cols_)
    throwConfig("template store: descriptor of " + std::to_string(d.cols) + "x" + std::to_string(d.rows) +
                " cells does not fit a store of " + std::to_string(cols_) + "x" + std::to_string(rows_));
  PreparedQuery q;
  double sum = 0;
  for (double v : d.values) sum += v;
  q.mean = sum / static_cast<double>(d.values.size());
  q.values = d.values;
  q.bytes = quantise(d.values, true, &q.residual);
  q.bytes.resize(q.bytes.size() + kPadding, 0);
  return q;
}

uint32_t TemplateStore::add(const descriptors::DenseDescriptor& d) {
  const PreparedQuery q = prepare(d);  // checks the size, computes the mean
  means_.push_back(q.mean);
  values_.insert(values_.end(), d.values.begin(), d.values.end());
  // Column-major block (twice over for panoramic), then keep the padding last.
  double residual = 0;
  const std::vector<uint8_t> block = quantise(d.values, false, &residual);
  residuals_.push_back(residual);
  max_residual_ = std::max(max_residual_, residual);
  bytes_.resize(bytes_.size() - kPadding);
  const int reps = cmp_.panoramic ? 2 : 1;
  for (int r = 0; r < reps; ++r) bytes_.insert(bytes_.end(), block.begin(), block.end());
  bytes_.resize(bytes_.size() + kPadding, 0);
  return static_cast<uint32_t>(means_.size() - 1);
}

// The exact comparison, in OpenRatSLAM's order (row by row, offsets
// ascending, a strictly better offset replaces the incumbent). A sum that
// already exceeds the template's best so far stops early, as in OpenRatSLAM,
// and one that exceeds `cap` too: the template then cannot rank and its key
// is reported as infinite.
TemplateStore::Scored TemplateStore::scoreExact(const PreparedQuery& q, uint32_t id, double cap) const {
  const double* cur = q.values.data();
  const double* tpl = values_.data() + static_cast<size_t>(id) * rows_ * cols_;
  const int X = cols_;
  Scored best{id, kInf, 0};
  if (cap == kInf && !cmp_.panoramic && !cmp_.full_overlap && cmp_.step == 1) {
    // No early stop wanted (every error is asked for): eight or four
    // neighbouring offsets at once, in registers. Each offset's sum takes
    // the same terms in the same order as the loop below, so it is the same
    // double.
    double sums[8];
    for (int oi = 0; oi < num_offsets_;) {
      const int left = num_offsets_ - oi;
      const int w = left >= 8 ? 8 : (left >= 4 ? 4 : 1);
      if (w == 8) centralSums<8>(cur, tpl + oi, X, rows_, cmp_.shift, sums);
      if (w == 4) centralSums<4>(cur, tpl + oi, X, rows_, cmp_.shift, sums);
      if (w == 1) centralSums<1>(cur, tpl + oi, X, rows_, cmp_.shift, sums);
      for (int k = 0; k < w; ++k)
        if (sums[k] < best.key) best = {id, sums[k], oi + k};
      oi += w;
    }
    return best;
  }
  for (int oi = 0; oi < num_offsets_; ++oi) {
    const int o = oi * cmp_.step;
    double s = 0;
    if (cmp_.full_overlap) {
      const int sh = o - cmp_.shift;
      const int qc = std::max(0, -sh), tc = std::max(0, sh), n = X - std::abs(sh);
      for (int y = 0; y < rows_; ++y)
        for (int j = 0; j < n; ++j) s += std::abs(cur[y * X + qc + j] - tpl[y * X + tc + j]);
      const double mean = s / (static_cast<double>(n) * rows_);
      if (mean < best.key && !(mean > cap)) best = {id, mean, oi};
      continue;
    }
    const double limit = std::min(best.key, cap);
    if (cmp_.panoramic) {
      for (int y = 0; y < rows_ && !(s > limit); ++y)
        for (int j = 0; j < X - o; ++j) s += std::abs(cur[y * X + j] - tpl[y * X + o + j]);
      for (int y = 0; y < rows_ && !(s > limit); ++y)
        for (int j = 0; j < o; ++j) s += std::abs(cur[y * X + X - o + j] - tpl[y * X + j]);
    } else {
      const int n = X - 2 * cmp_.shift;
      for (int y = 0; y < rows_ && !(s > limit); ++y)
        for (int j = 0; j < n; ++j) s += std::abs(cur[y * X + cmp_.shift + j] - tpl[y * X + o + j]);
    }
    if (s < best.key && !(s > cap)) best = {id, s, oi};
  }
  return best;
}

Match TemplateStore::toMatch(const Scored& s) const {
  Match m;
  m.id = s.id;
  m.error = (cmp_.total || cmp_.full_overlap) ? s.key : s.key / compared_cells_;
  const int o = s.offset * cmp_.step;
  m.shift = cmp_.panoramic ? o : o - cmp_.shift;
  return m;
}

// The 8-bit scan: bounds on the exact key of every template [0, end) not
// skipped. With a best 8-bit sum S over N cells per offset, the exact sum
// lies within N * (query residual + template residual) / scale of S / scale,
// because each cell's byte is within its residual of value * scale.
//
// With keep = k > 0 it keeps only the bounds that can still rank among the
// k best: a template whose lower bound exceeds the k-th lowest upper bound
// seen so far has k templates certainly better than it (the cutoff only
// falls as the scan goes on).
void TemplateStore::scan(const PreparedQuery& q, uint32_t end, const std::function<bool(uint32_t)>& skip,
                         size_t keep, std::vector<Bound>& out) const {
  out.clear();
  std::vector<double> lowest_hi;  // max-heap of the k lowest upper bounds
  double cutoff = kInf;
  uint64_t scanned = 0;
  std::vector<uint32_t> sums(kScanChunk);
  std::vector<int32_t> offsets(kScanChunk);
  std::vector<uint32_t> best_sum(kScanChunk);
  std::vector<int> best_cells(kScanChunk);
  std::vector<int32_t> best_offset(kScanChunk);
  const size_t rows = static_cast<size_t>(rows_);
  // A sum above `sum_cutoff` gives every template a lower bound above the
  // cutoff (its margin is at most the largest), with two byte units to
  // spare for rounding; it only saves computing the bound. Full overlap
  // compares sums of different lengths, so there it is never used.
  const double max_margin = q.residual + max_residual_ + kBoundSlack;
  double sum_cutoff = kInf;
  const auto updateSumCutoff = [&] {
    if (!cmp_.full_overlap) sum_cutoff = std::floor(cutoff * quant_scale_ + compared_cells_ * max_margin) + 2;
  };
  for (uint32_t begin = 0; begin < end; begin += kScanChunk) {
    const uint32_t count = std::min(kScanChunk, end - begin);
    SadBatch b;
    b.templates = bytes_.data() + static_cast<size_t>(begin) * block_bytes_;
    b.stride = block_bytes_;
    if (cmp_.full_overlap) {
      // One pass per shift over the chunk (each shift has its own run and
      // length); the lowest mean wins, compared as S1 * N2 < S2 * N1.
      for (int oi = 0; oi < num_offsets_; ++oi) {
        const int sh = oi * cmp_.step - cmp_.shift;
        const int n = cols_ - std::abs(sh);
        SadBatch bo = b;
        bo.query = q.bytes.data() + std::max(0, -sh) * rows;
        bo.templates += std::max(0, sh) * rows;
        bo.length = n * rows_;
        sadBest(kernel_, bo, count, sums.data(), offsets.data());
        for (uint32_t i = 0; i < count; ++i) {
          if (oi == 0 || static_cast<uint64_t>(sums[i]) * best_cells[i] <
                             static_cast<uint64_t>(best_sum[i]) * bo.length) {
            best_sum[i] = sums[i];
            best_cells[i] = bo.length;
            best_offset[i] = oi;
          }
        }
      }
    } else {
      b.query = q.bytes.data() + (cmp_.panoramic ? 0 : cmp_.shift * rows);
      b.num_offsets = num_offsets_;
      b.offset_bytes = cmp_.step * rows_;
      b.length = compared_cells_;
      sadBest(kernel_, b, count, best_sum.data(), best_offset.data());
      std::fill(best_cells.begin(), best_cells.end(), compared_cells_);
    }
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t id = begin + i;
      if (skip && skip(id)) continue;
      ++scanned;
      if (best_sum[i] > sum_cutoff) continue;
      const double cells = cmp_.full_overlap ? 1.0 : best_cells[i];
      const double mean_bytes = static_cast<double>(best_sum[i]) / best_cells[i];
      const double margin = q.residual + residuals_[id] + kBoundSlack;
      const Bound bound{id, cells * (mean_bytes - margin) / quant_scale_, cells * (mean_bytes + margin) / quant_scale_,
                        cells * mean_bytes / quant_scale_, best_offset[i]};
      if (keep > 0) {
        if (bound.lo > cutoff) continue;
        if (lowest_hi.size() < keep || bound.hi < lowest_hi.front()) {
          if (lowest_hi.size() == keep) {
            std::pop_heap(lowest_hi.begin(), lowest_hi.end());
            lowest_hi.pop_back();
          }
          lowest_hi.push_back(bound.hi);
          std::push_heap(lowest_hi.begin(), lowest_hi.end());
          if (lowest_hi.size() == keep) {
            cutoff = lowest_hi.front();
            updateSumCutoff();
          }
        }
      }
      out.push_back(bound);
    }
  }
  if (keep > 0) std::erase_if(out, [&](const Bound& b) { return b.lo > cutoff; });
  scanned_.n.fetch_add(scanned, std::memory_order_relaxed);
}

// The k best exact comparisons among templates [0, end) not skipped,
// ranked. The exact path scores every template; the fast path scores only
// those the scan cannot rule out, lowest bound first, and stops once a
// bound exceeds the k-th best exact key.
std::vector<TemplateStore::Scored> TemplateStore::bestScored(const PreparedQuery& q, uint32_t end, size_t k,
                                                             const std::function<bool(uint32_t)>& skip,
                                                             std::vector<Match>* scan_errors) const {
  std::vector<Scored> top;  // ranked, at most k
  std::vector<Bound> bounds;
  if (scan_errors) {  // every template's scan is wanted too: one scan serves both
    scan(q, end, skip, 0, bounds);
    scan_errors->clear();
    for (const Bound& b : bounds) scan_errors->push_back(toMatch({b.id, b.scan, b.offset}));
  }
  if (k == 0) return top;
  auto offer = [&](uint32_t id) {
    const double cap = top.size() == k ? top.back().key : kInf;
    const Scored s = scoreExact(q, id, cap);
    if (top.size() == k && !rankedBefore(s, top.back())) return;
    if (top.size() == k) top.pop_back();
    top.insert(std::upper_bound(top.begin(), top.end(), s, rankedBefore<Scored>), s);
  };
  if (path_ == StorePath::kExact) {
    for (uint32_t id = 0; id < end; ++id)
      if (!skip || !skip(id)) offer(id);
    return top;
  }
  if (!scan_errors) scan(q, end, skip, k, bounds);
  std::sort(bounds.begin(), bounds.end(),
            [](const Bound& a, const Bound& b) { return a.lo < b.lo || (a.lo == b.lo && a.id < b.id); });
  uint64_t scored = 0;
  for (const Bound& b : bounds) {
    if (top.size() == k && b.lo > top.back().key) break;
    offer(b.id);
    ++scored;
  }
  rescored_.n.fetch_add(scored, std::memory_order_relaxed);
  return top;
}

std::vector<TemplateStore::ErrorBound> TemplateStore::errorBounds(const PreparedQuery& q, uint32_t end) const {
  end = std::min<uint32_t>(end, static_cast<uint32_t>(size()));
  std::vector<Bound> bounds;
  scan(q, end, nullptr, 0, bounds);
  // The key is the error, or the sum over compared_cells_ cells.
  const double per = (cmp_.total || cmp_.full_overlap) ? 1.0 : compared_cells_;
  std::vector<ErrorBound> out;
  for (const Bound& b : bounds) out.push_back({b.lo / per, b.hi / per});
  return out;
}

Match TemplateStore::compare(const PreparedQuery& q, uint32_t id) const {
  if (id >= size()) throwConfig("template store: no template " + std::to_string(id));
  return toMatch(scoreExact(q, id, kInf));
}

std::vector<Match> TemplateStore::compareAll(const PreparedQuery& q, uint32_t end) const {
  end = std::min<uint32_t>(end, static_cast<uint32_t>(size()));
  std::vector<Match> out(end);
  for (uint32_t id = 0; id < end; ++id) out[id] = toMatch(scoreExact(q, id, kInf));
  return out;
}

std::vector<Match> TemplateStore::best(const PreparedQuery& q, uint32_t end, size_t k) const {
  end = std::min<uint32_t>(end, static_cast<uint32_t>(size()));
  std::vector<Match> out;
  for (const Scored& s : bestScored(q, end, k, nullptr)) out.push_back(toMatch(s));
  return out;
}

std::optional<Match> TemplateStore::bestGated(const PreparedQuery& q, double threshold) const {
  auto gated = [&](uint32_t id) {
    return cmp_.mean_gate && std::abs(q.mean - means_[id]) > threshold + kMeanGateEpsilon;
  };
  const std::vector<Scored> top = bestScored(q, static_cast<uint32_t>(size()), 1, gated);
  if (top.empty()) return std::nullopt;
  return toMatch(top[0]);
}

uint32_t TemplateStore::add(const descriptors::DescriptorValue& value) {
  return add(std::get<descriptors::DenseDescriptor>(value));
}

std::vector<Match> TemplateStore::best(const descriptors::DescriptorValue& query, uint32_t end,
                                       size_t k, std::vector<Match>* all) const {
  const PreparedQuery q = prepare(std::get<descriptors::DenseDescriptor>(query));
  end = std::min<uint32_t>(end, static_cast<uint32_t>(size()));
  std::vector<Match> out;
  for (const Scored& s : bestScored(q, end, k, nullptr, all)) out.push_back(toMatch(s));
  return out;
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
