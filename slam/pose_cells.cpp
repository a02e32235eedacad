#include "slam/pose_cells.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

// Bit-exact sums need every multiply rounded before its add: no fused
// multiply-add (GCC: the optimize attribute on the AVX-512 code below).
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

#if defined(__x86_64__)
#include <immintrin.h>
#define RATVISION_POSECELLS_AVX512 1
#endif

namespace ratvision::slam {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kCellsToAverage = 3;  // find_best's window: the best cell +- 3 in each dimension
constexpr int64_t kMaxCells = int64_t{1} << 26;
constexpr int kMaxCube = 255;  // pc_w_e_dim, pc_w_i_dim at most

bool haveAvx512() {
#ifdef RATVISION_POSECELLS_AVX512
  static const bool have = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") != 0;
  }();
  return have;
#else
  return false;
#endif
}

int wrap(int i, int dim) {
  const int m = i % dim;
  return m < 0 ? m + dim : m;
}

// OpenRatSLAM's weight cube: a Gaussian with `var` as its standard
// deviation, evaluated and normalised in the same order and arithmetic.
std::vector<double> gaussianCube(int dim, double var) {
  std::vector<double> w(static_cast<size_t>(dim) * dim * dim);
  const int c = dim / 2;
  double total = 0;
  size_t next = 0;
  for (int k = 0; k < dim; ++k) {
    for (int j = 0; j < dim; ++j) {
      for (int i = 0; i < dim; ++i) {
        const int q = -(i - c) * (i - c) - (j - c) * (j - c) - (k - c) * (k - c);
        w[next] = 1.0 / (var * std::sqrt(2.0 * kPi)) * std::exp(q / (2.0 * var * var));
        total += w[next];
        ++next;
      }
    }
  }
  for (double& v : w) v /= total;
  return w;
}

// wrap[o] = (o - half) mod dim for o in [0, dim + cube - 1): the target of
// offset o - half from cell 0.
std::vector<int> wrapTable(int dim, int cube) {
  std::vector<int> t(static_cast<size_t>(dim + cube));
  for (int o = 0; o < dim + cube; ++o) t[o] = wrap(o - cube / 2, dim);
  return t;
}

// A quarter-turn rotation q of a dim x dim layer, as OpenRatSLAM's
// rot90_square turns it: the rotated layer at (j, i) holds the original at
// originalOf(j, i); rotatedOf inverts it.
struct QuarterTurn {
  int q, last;  // last = dim - 1
  void originalOf(int j, int i, int& y, int& x) const {
    switch (q) {
      case 0: y = j, x = i; break;
      case 1: y = last - i, x = j; break;
      case 2: y = last - j, x = last - i; break;
      default: y = i, x = last - j; break;
    }
  }
  void rotatedOf(int y, int x, int& j, int& i) const {
    switch (q) {
      case 0: j = y, i = x; break;
      case 1: j = x, i = last - y; break;
      case 2: j = last - y, i = last - x; break;
      default: j = last - x, i = y; break;
    }
  }
};

}  // namespace

void PoseCellOptions::check(const std::string& where) const {
  for (auto [key, v] : {std::pair{"pc_w_e_dim", pc_w_e_dim}, std::pair{"pc_w_i_dim", pc_w_i_dim}}) {
    checkRange(where, key, v, 1, kMaxCube);
    if (v % 2 == 0) {
      throwConfig(where + ": key '" + key + "' = " + std::to_string(v) + " must be odd (a cube centred on its cell)");
    }
  }
  const int cube = std::max(pc_w_e_dim, pc_w_i_dim);
  for (auto [key, v] : {std::pair{"pc_dim_xy", pc_dim_xy}, std::pair{"pc_dim_th", pc_dim_th}}) {
    checkRange(where, key, v, 1, 4096);
    if (v < cube) {
      throwConfig(where + ": key '" + key + "' = " + std::to_string(v) + " is smaller than the weight cubes (pc_w_e_dim " +
                  std::to_string(pc_w_e_dim) + ", pc_w_i_dim " + std::to_string(pc_w_i_dim) + ")");
    }
  }
  const int64_t cells = int64_t{pc_dim_xy} * pc_dim_xy * pc_dim_th;
  if (cells > kMaxCells) {
    throwConfig(where + ": keys 'pc_dim_xy' = " + std::to_string(pc_dim_xy) + " and 'pc_dim_th' = " +
                std::to_string(pc_dim_th) + " give " + std::to_string(cells) + " cells; at most " +
                std::to_string(kMaxCells));
  }
  checkRange(where, "pc_w_e_var", pc_w_e_var, 1e-6, 1e6);
  checkRange(where, "pc_w_i_var", pc_w_i_var, 1e-6, 1e6);
  checkRange(where, "pc_cell_x_size", pc_cell_x_size, 1e-9, 1e9);
  constexpr double kMax = std::numeric_limits<double>::max();
  checkRange(where, "pc_global_inhib", pc_global_inhib, 0.0, 1.0);
  checkRange(where, "pc_vt_inject_energy", pc_vt_inject_energy, 0.0, kMax);
  checkRange(where, "vt_active_decay", vt_active_decay, 0.0, kMax);
  checkRange(where, "pc_vt_restore", pc_vt_restore, 0.0, kMax);
}

// ---------------------------------------------------------------- activity

PoseCellActivity::PoseCellActivity(const PoseCellOptions& o, PoseCellKernel kernel)
    : dim_xy_(o.pc_dim_xy),
      dim_th_(o.pc_dim_th),
      e_dim_(o.pc_w_e_dim),
      i_dim_(o.pc_w_i_dim),
      global_inhib_(o.pc_global_inhib),
      avx512_(kernel == PoseCellKernel::kAuto && haveAvx512()),
      excite_weights_(gaussianCube(o.pc_w_e_dim, o.pc_w_e_var)),
      inhibit_weights_(gaussianCube(o.pc_w_i_dim, o.pc_w_i_var)),
      excite_wrap_xy_(wrapTable(o.pc_dim_xy, o.pc_w_e_dim)),
      inhibit_wrap_xy_(wrapTable(o.pc_dim_xy, o.pc_w_i_dim)),
      cells_(static_cast<size_t>(o.pc_dim_xy) * o.pc_dim_xy * o.pc_dim_th, 0.0),
      scratch_(cells_.size(), 0.0),
      mark_x_(o.pc_dim_xy, 0),
      mark_y_(o.pc_dim_xy, 0),
      mark_th_(o.pc_dim_th, 0) {
  for (int i = 0; i < dim_xy_; ++i) {
    xy_sin_.push_back(std::sin(static_cast<double>(i + 1) * 2.0 * kPi / static_cast<double>(dim_xy_)));
    xy_cos_.push_back(std::cos(static_cast<double>(i + 1) * 2.0 * kPi / static_cast<double>(dim_xy_)));
  }
  for (int i = 0; i < dim_th_; ++i) {
    th_sin_.push_back(std::sin(static_cast<double>(i + 1) * 2.0 * kPi / static_cast<double>(dim_th_)));
    th_cos_.push_back(std::cos(static_cast<double>(i + 1) * 2.0 * kPi / static_cast<double>(dim_th_)));
  }
}

std::vector<int> PoseCellActivity::list(const Marks& marks) {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(marks.size()); ++i) {
    if (marks[i]) out.push_back(i);
  }
  return out;
}

PoseCellActivity::Marks PoseCellActivity::dilate(const Marks& marks, int half) {
  const int dim = static_cast<int>(marks.size());
  Marks out(marks.size(), 0);
  if (2 * half + 1 >= dim) {
    if (std::find(marks.begin(), marks.end(), 1) != marks.end()) std::fill(out.begin(), out.end(), 1);
    return out;
  }
  for (int i = 0; i < dim; ++i) {
    if (!marks[i]) continue;
    for (int d = -half; d <= half; ++d) out[wrap(i + d, dim)] = 1;
  }
  return out;
}

void PoseCellActivity::add(int x, int y, int th, double energy) {
  cells_[index(x, y, th)] += energy;
  mark_x_[x] = mark_y_[y] = mark_th_[th] = 1;
}

void PoseCellActivity::assign(const std::vector<double>& cells) {
  if (cells.size() != cells_.size()) {
    throwInput("pose cells: assign() got " + std::to_string(cells.size()) + " cells, expected " +
               std::to_string(cells_.size()));
  }
  cells_ = cells;
  std::fill(mark_x_.begin(), mark_x_.end(), 0);
  std::fill(mark_y_.begin(), mark_y_.end(), 0);
  std::fill(mark_th_.begin(), mark_th_.end(), 0);
  for (int th = 0; th < dim_th_; ++th) {
    for (int y = 0; y < dim_xy_; ++y) {
      for (int x = 0; x < dim_xy_; ++x) {
        if (at(x, y, th) != 0) mark_x_[x] = mark_y_[y] = mark_th_[th] = 1;
      }
    }
  }
}

namespace {

// Adds every active cell's spread over the cube into dst (all zero before).
// Each target cell must sum its contributions in the order of OpenRatSLAM's
// dense loop over sources (x, then y, then theta). One source column (x, y)
// is done at once: its contributions to a target row come in ascending
// theta, and columns follow each other in (x, y) order. A zero source adds
// +-0, which changes no sum.
struct ScatterJob {
  const double* src;
  double* dst;
  const double* weights;  // (dz * dim + dy) * dim + dx
  const int* wrap_xy;     // [o] = (o - half) mod dim_xy
  int dim_xy, dim;
  std::vector<int> xs, ys, ts;
  std::vector<size_t> layers;  // offsets of the target layers: ts dilated by half
  std::vector<int> first;      // per target layer: its range of terms
  std::vector<int> source;     // per term: its source, an index into ts (ascending per target layer)
  std::vector<int> weight;     // per term: its weight slab, dz * dim * dim
};

// The dim target rows of one layer (row dy at rows[dy], dim cells each):
// rows[dy][dx] += v[k] * w[weight[k] + dy * dim + dx], term by term. The rows
// are independent chains of adds, done together.
template <int kDim>
void addBlock(double* const* rows, const double* v, const int* weight, int n, const double* w, int dim) {
  if constexpr (kDim > 0) {
    double acc[kDim][kDim];
    for (int dy = 0; dy < kDim; ++dy) {
      for (int dx = 0; dx < kDim; ++dx) acc[dy][dx] = rows[dy][dx];
    }
    for (int k = 0; k < n; ++k) {
      const double* wk = w + weight[k];
      for (int dy = 0; dy < kDim; ++dy) {
        for (int dx = 0; dx < kDim; ++dx) acc[dy][dx] += v[k] * wk[dy * kDim + dx];
      }
    }
    for (int dy = 0; dy < kDim; ++dy) {
      for (int dx = 0; dx < kDim; ++dx) rows[dy][dx] = acc[dy][dx];
    }
  } else {
    for (int k = 0; k < n; ++k) {
      const double* wk = w + weight[k];
      for (int dy = 0; dy < dim; ++dy) {
        for (int dx = 0; dx < dim; ++dx) rows[dy][dx] += v[k] * wk[dy * dim + dx];
      }
    }
  }
}

#ifdef RATVISION_POSECELLS_AVX512
// The same with each row in one 8-lane register (dim <= 8). Per lane a
// multiply, then an add: the scalar arithmetic, never fused.
#if defined(__clang__)
#define RATVISION_AVX512 __attribute__((target("avx512f")))
#else
#define RATVISION_AVX512 __attribute__((target("avx512f"), optimize("fp-contract=off")))
#endif
template <int kDim>
RATVISION_AVX512 inline void addBlockAvx512(double* const* rows, const double* v, const int* weight, int n,
                                            const double* w) {
  constexpr __mmask8 m = static_cast<__mmask8>((1u << kDim) - 1);
  __m512d acc[kDim];
  for (int dy = 0; dy < kDim; ++dy) acc[dy] = _mm512_maskz_loadu_pd(m, rows[dy]);
  for (int k = 0; k < n; ++k) {
    const __m512d vk = _mm512_set1_pd(v[k]);
    const double* wk = w + weight[k];
    for (int dy = 0; dy < kDim; ++dy) {
      acc[dy] = _mm512_add_pd(acc[dy], _mm512_mul_pd(vk, _mm512_maskz_loadu_pd(m, wk + dy * kDim)));
    }
  }
  for (int dy = 0; dy < kDim; ++dy) _mm512_mask_storeu_pd(rows[dy], m, acc[dy]);
}

#endif

template <int kDim, bool kAvx512>
__attribute__((always_inline)) inline void scatterColumns(const ScatterJob& job) {
  const int dim = kDim > 0 ? kDim : job.dim;
  const int half = dim / 2, d = job.dim_xy;
  const size_t plane = static_cast<size_t>(d) * d;
  const std::vector<int>& ts = job.ts;
  const size_t n_layers = job.layers.size();
  std::vector<double> col(ts.size()), v(job.source.size());
  std::vector<uint8_t> active(n_layers);
  for (const int x : job.xs) {
    const bool inside = x >= half && x + half < d;  // no wrap along x
    for (const int y : job.ys) {
      bool any = false;
      for (size_t k = 0; k < ts.size(); ++k) {
        col[k] = job.src[ts[k] * plane + static_cast<size_t>(y) * d + x];
        any = any || col[k] != 0;
      }
      if (!any) continue;
      for (size_t i = 0; i < v.size(); ++i) v[i] = col[job.source[i]];
      for (size_t z = 0; z < n_layers; ++z) {
        bool nonzero = false;
        for (int i = job.first[z]; i < job.first[z + 1]; ++i) nonzero = nonzero || v[i] != 0;
        active[z] = nonzero;
      }
      size_t offset[kMaxCube];  // of each target row within its layer
      for (int dy = 0; dy < dim; ++dy) {
        offset[dy] = static_cast<size_t>(job.wrap_xy[y + dy]) * d + (inside ? x - half : 0);
      }
      for (size_t z = 0; z < n_layers; ++z) {
        if (!active[z]) continue;
        const int b = job.first[z], n = job.first[z + 1] - b;
        double* rows[kMaxCube];
        for (int dy = 0; dy < dim; ++dy) rows[dy] = job.dst + job.layers[z] + offset[dy];
        if (!inside) {
          for (int k = b; k < b + n; ++k) {
            const double* wk = job.weights + job.weight[k];
            for (int dy = 0; dy < dim; ++dy) {
              for (int dx = 0; dx < dim; ++dx) rows[dy][job.wrap_xy[x + dx]] += v[k] * wk[dy * dim + dx];
            }
          }
#ifdef RATVISION_POSECELLS_AVX512
        } else if constexpr (kAvx512) {
          addBlockAvx512<kDim>(rows, v.data() + b, job.weight.data() + b, n, job.weights);
#endif
        } else {
          addBlock<kDim>(rows, v.data() + b, job.weight.data() + b, n, job.weights, dim);
        }
      }
    }
  }
}

#ifdef RATVISION_POSECELLS_AVX512
RATVISION_AVX512 void scatterColumnsAvx512(const ScatterJob& job) {
  if (job.dim == 5) {
    scatterColumns<5, true>(job);
  } else if (job.dim == 7) {
    scatterColumns<7, true>(job);
  } else {
    scatterColumns<3, true>(job);
  }
}
#undef RATVISION_AVX512
#endif

}  // namespace

void PoseCellActivity::scatter(const std::vector<double>& weights, int dim, const std::vector<int>& wrap_xy) {
  const int half = dim / 2;
  ScatterJob job{cells_.data(), scratch_.data(), weights.data(), wrap_xy.data(), dim_xy_, dim,
                 list(mark_x_), list(mark_y_), list(mark_th_), {}, {}, {}, {}};
  const size_t plane = static_cast<size_t>(dim_xy_) * dim_xy_;
  for (const int z : list(dilate(mark_th_, half))) {
    job.layers.push_back(z * plane);
    job.first.push_back(static_cast<int>(job.source.size()));
    for (size_t k = 0; k < job.ts.size(); ++k) {
      const int dz = wrap(z - job.ts[k] + half, dim_th_);
      if (dz < dim) {
        job.source.push_back(static_cast<int>(k));
        job.weight.push_back(dz * dim * dim);
      }
    }
  }
  job.first.push_back(static_cast<int>(job.source.size()));
#ifdef RATVISION_POSECELLS_AVX512
  if ((dim == 3 || dim == 5 || dim == 7) && avx512_) {
    scatterColumnsAvx512(job);
    return;
  }
#endif
  if (dim == 5) {
    scatterColumns<5, false>(job);
  } else if (dim == 7) {
    scatterColumns<7, false>(job);
  } else {
    scatterColumns<0, false>(job);
  }
}

void PoseCellActivity::excite() {
  scatter(excite_weights_, e_dim_, excite_wrap_xy_);
  std::swap(cells_, scratch_);
  // scratch_ now holds the activity before: clear it where it can be non-zero.
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  for (const int t : list(mark_th_)) {
    for (const int y : ys) {
      for (const int x : xs) scratch_[index(x, y, t)] = 0.0;
    }
  }
  mark_x_ = dilate(mark_x_, e_dim_ / 2);
  mark_y_ = dilate(mark_y_, e_dim_ / 2);
  mark_th_ = dilate(mark_th_, e_dim_ / 2);
}

void PoseCellActivity::inhibit() {
  scatter(inhibit_weights_, i_dim_, inhibit_wrap_xy_);
  mark_x_ = dilate(mark_x_, i_dim_ / 2);
  mark_y_ = dilate(mark_y_, i_dim_ / 2);
  mark_th_ = dilate(mark_th_, i_dim_ / 2);
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  for (const int t : list(mark_th_)) {
    for (const int y : ys) {
      for (const int x : xs) {
        const size_t i = index(x, y, t);
        cells_[i] -= scratch_[i];
        scratch_[i] = 0.0;
      }
    }
  }
}

void PoseCellActivity::globalInhibit() {
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_), ts = list(mark_th_);
  Marks mx(mark_x_.size(), 0), my(mark_y_.size(), 0), mt(mark_th_.size(), 0);
  for (const int t : ts) {
    for (const int y : ys) {
      for (const int x : xs) {
        double& c = cells_[index(x, y, t)];
        c = c >= global_inhib_ ? c - global_inhib_ : 0.0;
        if (c != 0) mx[x] = my[y] = mt[t] = 1;
      }
    }
  }
  mark_x_ = std::move(mx);
  mark_y_ = std::move(my);
  mark_th_ = std::move(mt);
}

double PoseCellActivity::total() const {
  // Index order over the marked cells: the dense sum's order without its zeros.
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  double sum = 0;
  for (const int t : list(mark_th_)) {
    for (const int y : ys) {
      for (const int x : xs) sum += at(x, y, t);
    }
  }
  return sum;
}

double PoseCellActivity::normalise() {
  const double sum = total();
  if (!(sum > 0)) return sum;
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  for (const int t : list(mark_th_)) {
    for (const int y : ys) {
      for (const int x : xs) cells_[index(x, y, t)] /= sum;
    }
  }
  return sum;
}

// OpenRatSLAM turns each layer by a quarter-turn count so that its heading
// points between two axes, pads it with a zero border, spreads each cell over
// itself and three neighbours, folds the far border back onto row and column
// 0 and turns it back. The same sums per target cell, in rotated coordinates,
// over the marked cells and their neighbours.
void PoseCellActivity::translate(double cells) {
  double v = cells;
  double angle_to_add = 0;
  if (v < 0) {
    v = -v;
    angle_to_add = kPi;
  }
  if (v == 0) return;  // weights 1, 0, 0, 0: the identity
  const double c_size_th = (2.0 * kPi) / dim_th_;
  const Marks mx = dilate(mark_x_, 1), my = dilate(mark_y_, 1);
  const std::vector<int> xs = list(mx), ys = list(my);
  const int last = dim_xy_ - 1;
  const size_t plane = static_cast<size_t>(dim_xy_) * dim_xy_;
  for (const int t : list(mark_th_)) {
    const double dir = t * c_size_th + angle_to_add;
    const int quarter = static_cast<int>(std::floor(dir * 2.0 / kPi));
    const double dir90 = dir - std::floor(dir * 2 / kPi) * kPi / 2;
    const double sw = v * v * std::cos(dir90) * std::sin(dir90);
    const double se = v * std::sin(dir90) * (1.0 - v * std::cos(dir90));
    const double nw = v * std::cos(dir90) * (1.0 - v * std::sin(dir90));
    const double ne = 1.0 - sw - se - nw;
    const QuarterTurn turn{quarter % 4, last};
    const double* layer = cells_.data() + t * plane;
    double* out = scratch_.data() + t * plane;
    auto p = [&](int j, int i) {
      if (j < 0 || i < 0) return 0.0;  // the zero border
      int y, x;
      turn.originalOf(j, i, y, x);
      return layer[static_cast<size_t>(y) * dim_xy_ + x];
    };
    for (const int y : ys) {
      for (const int x : xs) {
        int j, i;
        turn.rotatedOf(y, x, j, i);
        double r = p(j, i) * ne + p(j, i - 1) * se + p(j - 1, i) * nw;
        r += p(j - 1, i - 1) * sw;
        if (j == 0 && i > 0) {
          r += p(last, i) * nw + p(last, i - 1) * sw;
        } else if (i == 0 && j > 0) {
          r += p(j, last) * se + p(j - 1, last) * sw;
        } else if (i == 0 && j == 0) {
          r += p(last, last) * sw;  // what leaves through (last, 0) and (0, last) is lost, as in OpenRatSLAM
        }
        out[static_cast<size_t>(y) * dim_xy_ + x] = r;
      }
    }
    double* back = cells_.data() + t * plane;
    for (const int y : ys) {
      for (const int x : xs) {
        const size_t k = static_cast<size_t>(y) * dim_xy_ + x;
        back[k] = out[k];
        out[k] = 0.0;
      }
    }
  }
  mark_x_ = mx;
  mark_y_ = my;
}

void PoseCellActivity::rotate(double radians) {
  if (radians == 0) return;
  const double c_size_th = (2.0 * kPi) / dim_th_;
  const double a = std::abs(radians) / c_size_th;
  // OpenRatSLAM subtracts 1 while the weight exceeds 1 (exact steps): the
  // fractional part, or 1 for a whole number of cells.
  double weight = a;
  if (weight > 1) {
    weight -= std::floor(weight);
    if (weight == 0) weight = 1.0;
  }
  if (weight == 0) weight = 1.0;
  // Source layers: theta - sign * floor(a) and theta - sign * ceil(a), mod dim_th.
  auto offset = [&](double cells_moved) {
    const int r = static_cast<int>(std::fmod(cells_moved, static_cast<double>(dim_th_)));
    return radians > 0 ? (dim_th_ - r) % dim_th_ : r;
  };
  const int off1 = offset(std::floor(a)), off2 = offset(std::ceil(a));
  Marks mt(mark_th_.size(), 0);
  for (int k = 0; k < dim_th_; ++k) {
    mt[k] = mark_th_[(k + off1) % dim_th_] | mark_th_[(k + off2) % dim_th_];
  }
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  const std::vector<int> old_ts = list(mark_th_);
  for (const int t : old_ts) {
    for (const int y : ys) {
      for (const int x : xs) {
        const size_t i = index(x, y, t);
        scratch_[i] = cells_[i];
        cells_[i] = 0.0;
      }
    }
  }
  for (const int k : list(mt)) {
    const int k1 = (k + off1) % dim_th_, k2 = (k + off2) % dim_th_;
    for (const int y : ys) {
      for (const int x : xs) {
        cells_[index(x, y, k)] = scratch_[index(x, y, k1)] * (1.0 - weight) + scratch_[index(x, y, k2)] * weight;
      }
    }
  }
  for (const int t : old_ts) {
    for (const int y : ys) {
      for (const int x : xs) scratch_[index(x, y, t)] = 0.0;
    }
  }
  mark_th_ = std::move(mt);
}

bool PoseCellActivity::findBest(Pose2& best) const {
  double max = 0;
  int bx = -1, by = -1, bt = -1;
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  for (const int t : list(mark_th_)) {
    for (const int y : ys) {
      for (const int x : xs) {
        if (at(x, y, t) > max) max = at(x, y, t), bx = x, by = y, bt = t;
      }
    }
  }
  if (bx < 0) return false;
  std::vector<double> x_sums(dim_xy_, 0.0), y_sums(dim_xy_, 0.0), th_sums(dim_th_, 0.0);
  const int n = 2 * kCellsToAverage + 1;
  for (int k = 0; k < n; ++k) {
    const int kw = wrap(bt + k - kCellsToAverage, dim_th_);
    for (int j = 0; j < n; ++j) {
      const int jw = wrap(by + j - kCellsToAverage, dim_xy_);
      for (int i = 0; i < n; ++i) {
        const int iw = wrap(bx + i - kCellsToAverage, dim_xy_);
        const double v = at(iw, jw, kw);
        th_sums[kw] += v;
        y_sums[jw] += v;
        x_sums[iw] += v;
      }
    }
  }
  // Population vector decoding, which handles the wrap-around.
  auto decode = [](const std::vector<double>& sums, const std::vector<double>& sin_lut,
                   const std::vector<double>& cos_lut, int dim) {
    double s = 0, c = 0;
    for (int i = 0; i < dim; ++i) {
      s += sin_lut[i] * sums[i];
      c += cos_lut[i] * sums[i];
    }
    double v = std::atan2(s, c) * dim / (2.0 * kPi) - 1.0;
    while (v < 0) v += dim;
    while (v > dim) v -= dim;
    return v;
  };
  best.x = decode(x_sums, xy_sin_, xy_cos_, dim_xy_);
  best.y = decode(y_sums, xy_sin_, xy_cos_, dim_xy_);
  best.theta = decode(th_sums, th_sin_, th_cos_, dim_th_);
  return true;
}

cv::Mat1b PoseCellActivity::image() const {
  std::vector<double> sums(static_cast<size_t>(dim_xy_) * dim_xy_, 0.0);
  const std::vector<int> xs = list(mark_x_), ys = list(mark_y_);
  for (const int t : list(mark_th_)) {
    for (const int y : ys) {
      for (const int x : xs) sums[static_cast<size_t>(y) * dim_xy_ + x] += at(x, y, t);
    }
  }
  const double max = *std::max_element(sums.begin(), sums.end());
  cv::Mat1b img(dim_xy_, dim_xy_, uchar{0});
  if (!(max > 0)) return img;
  for (int y = 0; y < dim_xy_; ++y) {
    for (int x = 0; x < dim_xy_; ++x) img(y, x) = cv::saturate_cast<uchar>(255.0 * sums[y * dim_xy_ + x] / max);
  }
  return img;
}

// ----------------------------------------------------------------- network

namespace {
const PoseCellOptions& checked(const PoseCellOptions& o) {
  o.check("posecells");
  return o;
}
}  // namespace

PoseCellNetwork::PoseCellNetwork(const PoseCellOptions& options, PoseCellKernel kernel)
    : options_(checked(options)), activity_(options_, kernel) {
  // OpenRatSLAM starts with one active cell in the middle.
  best_.x = std::floor(options_.pc_dim_xy / 2.0);
  best_.y = std::floor(options_.pc_dim_xy / 2.0);
  best_.theta = std::floor(options_.pc_dim_th / 2.0);
  activity_.add(static_cast<int>(best_.x), static_cast<int>(best_.y), static_cast<int>(best_.theta), 1.0);
}

void PoseCellNetwork::step(const FrameInput& in) {
  const std::string at = "pose cells, frame " + std::to_string(in.frame);
  const double vtrans = in.odo.vtrans * in.dt, vrot = in.odo.vrot * in.dt;
  if (!std::isfinite(in.dt) || in.dt < 0) throwInput(at + ": dt = " + std::to_string(in.dt) + " must be finite and >= 0");
  if (!std::isfinite(vtrans) || !std::isfinite(vrot) || !std::isfinite(vtrans / options_.pc_cell_x_size)) {
    throwInput(at + ": odometry vtrans = " + std::to_string(in.odo.vtrans) + ", vrot = " + std::to_string(in.odo.vrot) +
               " is not finite over dt");
  }
  if (in.template_id == matching::kBlankTemplate) {
    if (in.new_template) throwInput(at + ": a blank frame cannot learn a template");
  } else if (in.new_template && in.template_id != views_.size()) {
    throwInput(at + ": new template " + std::to_string(in.template_id) + ", expected " + std::to_string(views_.size()) +
               " (templates are learnt in order)");
  } else if (!in.new_template && in.template_id >= views_.size()) {
    throwInput(at + ": template " + std::to_string(in.template_id) + " is not known (" +
               std::to_string(views_.size()) + " learnt)");
  }
  if (!first_frame_) odometry(vtrans, vrot, in.frame);
  first_frame_ = false;
  if (in.template_id != matching::kBlankTemplate) view(in.template_id);
}

void PoseCellNetwork::odometry(double vtrans, double vrot, uint32_t frame) {
  activity_.excite();
  activity_.inhibit();
  activity_.globalInhibit();
  const double total = activity_.normalise();
  if (!(total > 0)) {
    throwConfig("pose cells, frame " + std::to_string(frame) + ": no activity is left after global inhibition " +
                "(pc_global_inhib = " + detail::shortDump(Json(options_.pc_global_inhib)) + ")");
  }
  activity_.translate(vtrans / options_.pc_cell_x_size);
  activity_.rotate(vrot);
  activity_.findBest(best_);
}

void PoseCellNetwork::view(uint32_t id) {
  const double floor = options_.vt_active_decay;
  if (id >= views_.size()) {
    views_.push_back({best_.x, best_.y, best_.theta, floor});
  } else {
    ViewCell& v = views_[id];
    const size_t n = views_.size();
    if (n < 10 || id < n - 10) {  // not one of the 10 newest (OpenRatSLAM's unsigned size - 10)
      if (id == current_template_) {
        v.decay += options_.vt_active_decay;
        if (!v.raised && v.decay > floor) {
          v.raised = true;
          raised_.push_back(id);
        }
      }
      const double energy = options_.pc_vt_inject_energy * 1.0 / 30.0 * (30.0 - std::exp(1.2 * v.decay));
      if (energy > 0) {
        const int dim_xy = options_.pc_dim_xy, dim_th = options_.pc_dim_th;
        double th = v.th;  // OpenRatSLAM adds the template's relative angle here: 0
        if (th < 0) th = dim_th + th;
        if (th >= dim_th) th = th - dim_th;
        const int x = static_cast<int>(v.x), y = static_cast<int>(v.y), t = static_cast<int>(th);
        if (x >= 0 && x < dim_xy && y >= 0 && y < dim_xy && t >= 0 && t < dim_th) activity_.add(x, y, t, energy);
      }
    }
  }
  // Every template recovers; those at the floor stay there.
  size_t kept = 0;
  for (const uint32_t r : raised_) {
    ViewCell& v = views_[r];
    v.decay -= options_.pc_vt_restore;
    if (v.decay < floor) v.decay = floor;
    if (v.decay > floor) {
      raised_[kept++] = r;
    } else {
      v.raised = false;
    }
  }
  raised_.resize(kept);
  current_template_ = id;
}

double PoseCellNetwork::distance(const Pose2& a, const Pose2& b) const {
  auto delta = [](double p, double q, double dim) {
    const double d = std::fmod(std::abs(p - q), dim);
    return std::min(d, dim - d);
  };
  const double dx = delta(a.x, b.x, options_.pc_dim_xy);
  const double dy = delta(a.y, b.y, options_.pc_dim_xy);
  const double dt = delta(a.theta, b.theta, options_.pc_dim_th);
  return std::sqrt(dx * dx + dy * dy + dt * dt);
}

}  // namespace ratvision::slam
