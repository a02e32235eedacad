#include "matching/sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "common/error.h"
#include "common/options.h"

namespace ratvision::matching {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool isOpenSeqSlam2(const std::string& method) { return method == "traj" || method == "cone" || method == "hybrid"; }

// MATLAB's colon a:step:b for a step > 0: a + i*step while within b (to a
// relative tolerance, as MATLAB's colon allows for rounding).
std::vector<double> colon(double a, double step, double b) {
  std::vector<double> out;
  const auto n = static_cast<long>(std::floor((b - a) / step + 1e-10));
  for (long i = 0; i <= n; ++i) out.push_back(a + static_cast<double>(i) * step);
  return out;
}

// out[r] = the sum over k of cols[k][r] for r in [0, n), each in k order
// (as the plain loop adds them); blocks of 8 anchors stay in registers
// across the columns.
void trajectorySums(const std::vector<const double*>& cols, size_t n, double* out) {
  constexpr size_t kBlock = 8;
  size_t r = 0;
  for (; r + kBlock <= n; r += kBlock) {
    double a[kBlock] = {};
    for (const double* col : cols) {
      const double* c = col + r;
      for (size_t b = 0; b < kBlock; ++b) a[b] += c[b];
    }
    for (size_t b = 0; b < kBlock; ++b) out[r + b] = a[b];
  }
  for (; r < n; ++r) {
    double a = 0.0;
    for (const double* col : cols) a += col[r];
    out[r] = a;
  }
}

// doContrastEnhancement.m: each cell against the mean and standard
// deviation (n - 1) of the cells within +-h of it (clipped at the ends). A
// window whose cells are all equal has no contrast: 0 (its mean, rounded,
// need not equal its cells, which would make rounding noise a strong
// contrast). Cells whose window is whole go 8 at a time, each with its sums
// in the same order as the clipped ones.
void enhanceColumn(const double* d, size_t n, size_t h, double* e) {
  if (h == 0) {
    std::copy(d, d + n, e);
    return;
  }
  const auto one = [&](size_t i) {
    const size_t a = i > h ? i - h : 0, b = std::min(n - 1, i + h);
    const double cnt = static_cast<double>(b - a + 1);
    double sum = 0.0, lo = d[a], hi = d[a];
    for (size_t t = a; t <= b; ++t) {
      sum += d[t];
      lo = std::min(lo, d[t]);
      hi = std::max(hi, d[t]);
    }
    const double mean = sum / cnt;
    double ss = 0.0;
    for (size_t t = a; t <= b; ++t) ss += (d[t] - mean) * (d[t] - mean);
    const double sd = b > a ? std::sqrt(ss / (cnt - 1.0)) : 0.0;
    e[i] = lo < hi && sd > 0.0 ? (d[i] - mean) / sd : 0.0;
  };
  constexpr size_t kBlock = 8;
  const size_t w = 2 * h + 1;
  const double cnt = static_cast<double>(w);
  size_t i = 0;
  for (; i < std::min(h, n); ++i) one(i);
  for (; i + h < n && i + kBlock + h <= n; i += kBlock) {
    const double* x = d + (i - h);  // cell i + b's window is x[b .. b + 2h]
    double mean[kBlock] = {}, ss[kBlock] = {}, lo[kBlock], hi[kBlock];
    for (size_t b = 0; b < kBlock; ++b) lo[b] = hi[b] = x[b];
    for (size_t t = 0; t < w; ++t) {
      for (size_t b = 0; b < kBlock; ++b) {
        mean[b] += x[b + t];
        lo[b] = std::min(lo[b], x[b + t]);
        hi[b] = std::max(hi[b], x[b + t]);
      }
    }
    for (size_t b = 0; b < kBlock; ++b) mean[b] /= cnt;
    for (size_t t = 0; t < w; ++t)
      for (size_t b = 0; b < kBlock; ++b) ss[b] += (x[b + t] - mean[b]) * (x[b + t] - mean[b]);
    for (size_t b = 0; b < kBlock; ++b) {
      const double sd = std::sqrt(ss[b] / (cnt - 1.0));
      e[i + b] = lo[b] < hi[b] && sd > 0.0 ? (d[i + b] - mean[b]) / sd : 0.0;
    }
  }
  for (; i < n; ++i) one(i);
}

}  // namespace

void SequenceOptions::check(const std::string& where) const {
  if (method != "openseqslam" && !isOpenSeqSlam2(method)) {
    throwConfig(where + ": key 'method' = \"" + method + "\" is not one of openseqslam, traj, cone, hybrid");
  }
  checkRange(where, "ds", ds, 2, 10000);
  if (method == "openseqslam" && ds % 2 != 0) {
    throwConfig(where + ": key 'ds' = " + std::to_string(ds) +
                " must be even for method openseqslam (OpenSeqSLAM rounds an odd ds up)");
  }
  checkRange(where, "vmin", vmin, 1e-3, 100.0);
  checkRange(where, "vmax", vmax, 1e-3, 100.0);
  if (vmin > vmax) {
    throwConfig(where + ": key 'vmin' = " + detail::shortDump(Json(vmin)) + " is above 'vmax' = " +
                detail::shortDump(Json(vmax)));
  }
  if (method == "openseqslam" && vmin < 0.5) {
    throwConfig(where + ": key 'vmin' = " + detail::shortDump(Json(vmin)) +
                " is below 0.5, where OpenSeqSLAM's match (start + ds/2) can lie beyond the trajectory");
  }
  checkRange(where, "v_step", v_step, 1e-3, 100.0);
  checkRange(where, "threshold", threshold, 0.0, 1.0);
  if (threshold == 1.0) {
    throwConfig(where + ": key 'threshold' = 1 would claim every query, also those with no distinct rival (score 1)");
  }
  checkRange(where, "contrast_window", contrast_window, 0, 1000000);
  checkRange(where, "uniqueness_window", uniqueness_window, 0, 1000000);
  for (const auto& [key, value] : {std::pair{"contrast_window", contrast_window},
                                   std::pair{"uniqueness_window", uniqueness_window}}) {
    if (value % 2 != 0) {
      throwConfig(where + ": key '" + key + "' = " + std::to_string(value) +
                  " must be even (both references take +-window/2 references)");
    }
  }
}

size_t SequencePosing::rowsOf(size_t j) const {
  if (!one_sequence) return refs;
  return j > min_gap ? j - min_gap : 0;
}

std::vector<double> enhancedColumn(const std::vector<double>& d, int contrast_window) {
  std::vector<double> e(d.size());
  enhanceColumn(d.data(), d.size(), static_cast<size_t>(contrast_window / 2), e.data());
  return e;
}

SequenceShape sequenceShape(const SequenceOptions& o, bool one_sequence) {
  SequenceShape shape;
  if (o.method == "openseqslam") {
    // doFindMatches.m: columns n_start .. n_start + ds around the query
    // (centred; online the query is the last), moves vmin*ds : vmax*ds,
    // reference offsets floor(k * move / ds) from the start, which is the
    // match's reference - ds/2 (the match is start + ds/2).
    const int a = one_sequence ? o.ds : o.ds / 2;
    for (int k = 0; k <= o.ds; ++k) shape.columns.push_back(k - a);
    for (double move : colon(o.vmin * o.ds, 1.0, o.vmax * o.ds)) {
      SequenceTrajectory t;
      t.v = move / o.ds;
      for (int k = 0; k <= o.ds; ++k) t.rows.push_back(static_cast<int>(std::floor(k * t.v)) - a);
      shape.trajectories.push_back(std::move(t));
    }
    return shape;
  }
  // SeqSLAMInstance.m trajectoryOffsets: ds columns q = (0..ds-1) - floor(ds/2)
  // (online: ending at the query), the distinct velocities those of the
  // first column's integer offsets round(q1*vmin) .. round(q1*vmax), and
  // for traj the steps vmin : v_step : vmax snapped to the closest of them.
  const int a = one_sequence ? o.ds - 1 : o.ds / 2;
  for (int k = 0; k < o.ds; ++k) shape.columns.push_back(k - a);
  const double q1 = -a;
  std::vector<double> unique_vs;
  for (long start = std::lround(q1 * o.vmin); start >= std::lround(q1 * o.vmax); --start)
    unique_vs.push_back(-(static_cast<double>(start) / a));
  std::vector<double> vs = unique_vs;
  if (o.method == "traj") {
    vs.clear();
    for (double v : colon(o.vmin, o.v_step, o.vmax)) {
      size_t best = 0;
      for (size_t i = 1; i < unique_vs.size(); ++i)
        if (std::abs(unique_vs[i] - v) < std::abs(unique_vs[best] - v)) best = i;
      vs.push_back(unique_vs[best]);
    }
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
  }
  for (double v : vs) {
    SequenceTrajectory t;
    t.v = v;
    for (int q : shape.columns) t.rows.push_back(static_cast<int>(std::round(q * v)));
    shape.trajectories.push_back(std::move(t));
  }
  return shape;
}

SequenceMatcher::SequenceMatcher(const SequenceOptions& options, const SequencePosing& posing, size_t k,
                                 const std::string& where)
    : options_(options), posing_(posing), k_(k) {
  options_.check(where);
  shape_ = sequenceShape(options_, posing_.one_sequence);
  if (posing_.one_sequence && posing_.refs != posing_.queries) {
    throwInput(where + ": one sequence needs as many references as queries (" + std::to_string(posing_.refs) +
               " and " + std::to_string(posing_.queries) + ")");
  }
  span_ = static_cast<size_t>(shape_.columns.back() - shape_.columns.front() + 1);
  if (span_ > posing_.queries) {
    throwConfig(where + ": key 'ds' = " + std::to_string(options_.ds) + " needs at least " +
                std::to_string(span_) + " queries; the data has " + std::to_string(posing_.queries));
  }
  for (const auto& [key, value] : {std::pair{"contrast_window", options_.contrast_window},
                                   std::pair{"uniqueness_window", options_.uniqueness_window}}) {
    if (static_cast<size_t>(value) > posing_.refs) {
      throwConfig(where + ": key '" + key + "' = " + std::to_string(value) +
                  " is larger than the data's " + std::to_string(posing_.refs) + " references");
    }
  }
  for (const SequenceTrajectory& t : shape_.trajectories)
    for (int r : t.rows) pad_ = std::max(pad_, std::abs(r));
  ++pad_;
  stride_ = posing_.refs + 2 * static_cast<size_t>(pad_);
  ring_.assign(span_ * stride_, kInf);
  best_raw_ring_.assign(span_, -1);
  raw_.resize(posing_.queries);
  out_.resize(posing_.queries);
  for (size_t q = 0; q < posing_.queries; ++q) {
    out_[q].matches.query = static_cast<uint32_t>(q);
    out_[q].matches.ref_end = static_cast<uint32_t>(posing_.rowsOf(q));
  }
}

const double* SequenceMatcher::column(size_t j) const { return ring_.data() + (j % span_) * stride_ + pad_; }

void SequenceMatcher::addColumn(const std::vector<double>& d) {
  const size_t j = next_column_;
  if (j >= posing_.queries) throwInput("sequence: more than the " + std::to_string(posing_.queries) + " query columns");
  const size_t n = posing_.rowsOf(j);
  if (d.size() != n) {
    throwInput("sequence: query column " + std::to_string(j) + " has " + std::to_string(d.size()) +
               " distances, not " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(d[i])) {
      throwInput("sequence: query column " + std::to_string(j) + ", reference " + std::to_string(i) +
                 ": distance is not finite");
    }
  }
  // doContrastEnhancement.m: each cell against the mean and standard
  // deviation (n - 1) of the references within +-R/2 in its column.
  double* e = ring_.data() + (j % span_) * stride_ + pad_;
  std::fill(e - pad_, e - pad_ + stride_, kInf);
  enhanceColumn(d.data(), n, static_cast<size_t>(options_.contrast_window / 2), e);
  for (size_t i = 0; i < n; ++i) {
    if (!any_ || e[i] < min_) min_ = e[i];
    any_ = true;
  }
  // The column's best reference by raw distance (hybrid, cone), the first on
  // a tie as MATLAB's min; a column whose distances are all equal (a blank
  // query) has none.
  int64_t best = -1;
  bool flat = true;
  for (size_t i = 0; i < n; ++i) {
    if (best < 0 || d[i] < d[static_cast<size_t>(best)]) best = static_cast<int64_t>(i);
    flat = flat && d[i] == d[0];
  }
  best_raw_ring_[j % span_] = flat ? -1 : best;
  ++next_column_;
  const int last = shape_.columns.back();
  if (static_cast<int64_t>(j) - last + shape_.columns.front() >= 0) search(j - static_cast<size_t>(last));
}

void SequenceMatcher::search(size_t q) {
  const size_t n = posing_.rowsOf(q);
  Raw& raw = raw_[q];
  raw.shift_min = min_;
  if (n == 0) return;
  const std::string& method = options_.method;
  const std::vector<int>& cols = shape_.columns;
  const size_t num_v = shape_.trajectories.size();
  const auto columnOf = [&](size_t k) { return static_cast<size_t>(static_cast<int64_t>(q) + cols[k]); };
  // hybrid, cone: the best reference (raw distance) of each column of the window
  std::vector<int64_t> bests;
  for (size_t k = 0; k < cols.size(); ++k) bests.push_back(best_raw_ring_[columnOf(k) % span_]);
  std::vector<double>& score = score_;
  std::vector<double>& acc = acc_;
  std::vector<uint32_t>& best_traj = best_traj_;
  score.assign(n, kInf);
  acc.resize(n);
  best_traj.assign(n, 0);
  std::vector<std::vector<uint8_t>> inside(method == "cone" ? num_v : 0);  // cone: trajectories in the data
  // Per trajectory shape, the first cell of each column for anchor 0 (a
  // cell outside the data is +inf, and so is every sum through it).
  std::vector<std::vector<const double*>> starts(num_v, std::vector<const double*>(cols.size()));
  for (size_t v = 0; v < num_v; ++v)
    for (size_t k = 0; k < cols.size(); ++k) starts[v][k] = column(columnOf(k)) + shape_.trajectories[v].rows[k];
  if (method == "cone") {
    for (size_t v = 0; v < num_v; ++v) {
      trajectorySums(starts[v], n, acc.data());
      inside[v].resize(n);
      for (size_t r = 0; r < n; ++r) inside[v][r] = std::isfinite(acc[r]);
    }
  } else {
    // hybrid (SeqSLAMInstance.m searchScore): a trajectory through none of
    // the window's best references is dropped (any of them, in any column).
    std::vector<std::vector<uint8_t>> allowed(method == "hybrid" ? num_v : 0);
    for (size_t v = 0; v < allowed.size(); ++v) {
      allowed[v].assign(n, 0);
      for (int64_t b : bests) {
        if (b < 0) continue;
        for (int rk : shape_.trajectories[v].rows) {
          const int64_t r = b - rk;
          if (r >= 0 && r < static_cast<int64_t>(n)) allowed[v][static_cast<size_t>(r)] = 1;
        }
      }
    }
    // Each anchor's smallest sum over the shapes, the first shape on a tie;
    // blocks of 8 anchors stay in registers across shapes and columns, and
    // each sum is added in column order, as the plain loop adds it.
    constexpr size_t kBlock = 8;
    const auto block = [&](size_t r0, size_t width) {
      double best[kBlock], sum[kBlock];
      uint32_t which[kBlock] = {};
      for (size_t b = 0; b < width; ++b) best[b] = kInf;
      for (size_t v = 0; v < num_v; ++v) {
        for (size_t b = 0; b < width; ++b) sum[b] = 0.0;
        for (const double* col : starts[v])
          for (size_t b = 0; b < width; ++b) sum[b] += col[r0 + b];
        if (!allowed.empty())
          for (size_t b = 0; b < width; ++b) sum[b] = allowed[v][r0 + b] ? sum[b] : kInf;
        const auto vi = static_cast<uint32_t>(v);
        for (size_t b = 0; b < width; ++b) {
          const uint32_t lower = 0u - static_cast<uint32_t>(sum[b] < best[b]);
          best[b] = std::min(sum[b], best[b]);
          which[b] = (vi & lower) | (which[b] & ~lower);
        }
      }
      for (size_t b = 0; b < width; ++b) {
        score[r0 + b] = best[b];
        best_traj[r0 + b] = which[b];
      }
    };
    size_t r0 = 0;
    for (; r0 + kBlock <= n; r0 += kBlock) block(r0, kBlock);
    if (r0 < n) block(r0, n - r0);
  }
  if (method == "cone") {
    // SeqSLAMInstance.m searchScore: 1 - the share of columns whose best
    // reference lies on one of the trajectories in the data; the trajectory
    // shown is the middle one of those.
    std::vector<size_t> in;
    for (size_t r = 0; r < n; ++r) {
      in.clear();
      for (size_t v = 0; v < num_v; ++v)
        if (inside[v][r]) in.push_back(v);
      if (in.empty()) continue;
      int hits = 0;
      for (size_t k = 0; k < cols.size(); ++k) {
        bool hit = false;
        for (size_t v : in) hit = hit || static_cast<int64_t>(r) + shape_.trajectories[v].rows[k] == bests[k];
        hits += hit;
      }
      score[r] = 1.0 - static_cast<double>(hits) / options_.ds;
      best_traj[r] = static_cast<uint32_t>(in[(in.size() + 1) / 2 - 1]);
    }
  }
  // The k best anchors, and the rival: the best outside +-window/2 of the best.
  std::vector<uint32_t> order;
  for (size_t r = 0; r < n; ++r)
    if (std::isfinite(score[r])) order.push_back(static_cast<uint32_t>(r));
  if (order.empty()) return;
  const size_t keep = std::min(k_, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<long>(keep), order.end(), [&](uint32_t a, uint32_t b) {
    return score[a] < score[b] || (score[a] == score[b] && a < b);
  });
  for (size_t i = 0; i < keep; ++i) raw.ranked.push_back({order[i], score[order[i]], 0});
  const uint32_t best = order[0];
  const auto half = static_cast<int64_t>(options_.uniqueness_window / 2);
  for (size_t r = 0; r < n; ++r) {
    if (std::abs(static_cast<int64_t>(r) - static_cast<int64_t>(best)) <= half || !std::isfinite(score[r])) continue;
    if (!raw.has_rival || score[r] < raw.rival) raw.rival = score[r];
    raw.has_rival = true;
  }
  SequenceMatch& m = out_[q];
  m.first_column = columnOf(0);
  for (int rk : shape_.trajectories[best_traj[best]].rows) m.trajectory.push_back(static_cast<int64_t>(best) + rk);
}

std::vector<SequenceMatch> SequenceMatcher::finish() {
  if (next_column_ != posing_.queries) {
    throwInput("sequence: " + std::to_string(next_column_) + " of the " + std::to_string(posing_.queries) +
               " query columns were given");
  }
  // Sums of the enhanced matrix shifted to a minimum of 0 (OpenSeqSLAM's
  // DD - min(min(DD))): every trajectory has the same length, so the shift
  // is L * min on each sum. Online, the minimum is that of the columns seen
  // when the query was searched.
  const bool cone = options_.method == "cone";
  const double length = static_cast<double>(shape_.columns.size());
  for (size_t q = 0; q < posing_.queries; ++q) {
    Raw& raw = raw_[q];
    const double c = cone ? 0.0 : length * (posing_.one_sequence ? raw.shift_min : min_);
    const double den = raw.has_rival ? raw.rival - c : 0.0;
    for (const Match& r : raw.ranked) {
      Match m = r;
      m.error = den > 0.0 && std::isfinite(den) ? (r.error - c) / den : 1.0;  // no rival: no distinctness
      out_[q].matches.best.push_back(m);
    }
  }
  return std::move(out_);
}

}  // namespace ratvision::matching
