// The pose cell network: each stage against values computed by hand and
// against its properties (conservation, wrap-around, shift equivariance,
// movement along each layer's heading), the whole network against a plain
// dense network written here (bit for bit over random frames, both kernels),
// and against OpenRatSLAM's own PosecellNetwork on a replayed sequence.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "slam/pose_cells.h"

namespace ratvision::slam {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr uint32_t kBlank = matching::kBlankTemplate;

// OpenRatSLAM's network as plainly as it can be written: every stage loops
// over every cell; path integration turns each layer quarter by quarter,
// pads it with a zero border, applies the four weights circularly in the
// padded layer, folds the far border back onto row and column 0 and turns
// it back; every template's decay recovers at every view.
class DenseNetwork {
 public:
  explicit DenseNetwork(const PoseCellOptions& o)
      : o_(o), d_(o.pc_dim_xy), t_(o.pc_dim_th), cells_(static_cast<size_t>(d_) * d_ * t_, 0.0) {
    excite_ = cube(o.pc_w_e_dim, o.pc_w_e_var);
    inhibit_ = cube(o.pc_w_i_dim, o.pc_w_i_var);
    best_ = {std::floor(d_ / 2.0), std::floor(d_ / 2.0), std::floor(t_ / 2.0)};
    at(static_cast<int>(best_.x), static_cast<int>(best_.y), static_cast<int>(best_.theta)) = 1.0;
  }

  void step(const FrameInput& in) {
    if (!first_) odometry(in.odo.vtrans * in.dt, in.odo.vrot * in.dt);
    first_ = false;
    if (in.template_id != kBlank) view(in.template_id);
  }
  const std::vector<double>& cells() const { return cells_; }
  Pose2 pose() const { return best_; }

 private:
  struct View {
    double x, y, th, decay;
  };

  static int mod(int i, int n) { return ((i % n) + n) % n; }
  size_t index(int x, int y, int t) const { return (static_cast<size_t>(t) * d_ + y) * d_ + x; }
  double& at(int x, int y, int t) { return cells_[index(x, y, t)]; }

  static std::vector<double> cube(int dim, double var) {
    std::vector<double> w;
    double total = 0;
    const int c = dim / 2;
    for (int k = 0; k < dim; ++k) {
      for (int j = 0; j < dim; ++j) {
        for (int i = 0; i < dim; ++i) {
          const int q = -(i - c) * (i - c) - (j - c) * (j - c) - (k - c) * (k - c);
          w.push_back(1.0 / (var * std::sqrt(2.0 * kPi)) * std::exp(q / (2.0 * var * var)));
          total += w.back();
        }
      }
    }
    for (double& v : w) v /= total;
    return w;
  }

  std::vector<double> spread(const std::vector<double>& w, int dim) const {
    std::vector<double> out(cells_.size(), 0.0);
    std::vector<int> wrap_xy, wrap_th;  // [i + d] = (i + d - dim / 2) mod size
    for (int i = 0; i < d_ + dim; ++i) wrap_xy.push_back(mod(i - dim / 2, d_));
    for (int i = 0; i < t_ + dim; ++i) wrap_th.push_back(mod(i - dim / 2, t_));
    for (int x = 0; x < d_; ++x) {
      for (int y = 0; y < d_; ++y) {
        for (int t = 0; t < t_; ++t) {
          const double v = cells_[index(x, y, t)];
          if (v == 0) continue;
          int n = 0;
          for (int dz = 0; dz < dim; ++dz) {
            for (int dy = 0; dy < dim; ++dy) {
              for (int dx = 0; dx < dim; ++dx) {
                out[index(wrap_xy[x + dx], wrap_xy[y + dy], wrap_th[t + dz])] += v * w[n++];
              }
            }
          }
        }
      }
    }
    return out;
  }

  void odometry(double vtrans, double vrot) {
    cells_ = spread(excite_, o_.pc_w_e_dim);
    const std::vector<double> inhibition = spread(inhibit_, o_.pc_w_i_dim);
    for (size_t i = 0; i < cells_.size(); ++i) cells_[i] -= inhibition[i];
    for (double& v : cells_) v = v >= o_.pc_global_inhib ? v - o_.pc_global_inhib : 0.0;
    double total = 0;
    for (const double v : cells_) total += v;
    for (double& v : cells_) v /= total;
    translate(vtrans / o_.pc_cell_x_size);
    rotate(vrot);
    findBest();
  }

  // One quarter turn: (row j, column i) goes to (i, d - 1 - j).
  std::vector<double> turn(std::vector<double> layer, int quarters) const {
    for (int n = 0; n < quarters; ++n) {
      std::vector<double> next(layer.size());
      for (int j = 0; j < d_; ++j) {
        for (int i = 0; i < d_; ++i) next[i * d_ + (d_ - 1 - j)] = layer[j * d_ + i];
      }
      layer = next;
    }
    return layer;
  }

  void translate(double v) {
    double angle_to_add = 0;
    if (v < 0) {
      v = -v;
      angle_to_add = kPi;
    }
    const double c = (2.0 * kPi) / t_;
    const int p = d_ + 2;
    const size_t plane = static_cast<size_t>(d_) * d_;
    for (int t = 0; t < t_; ++t) {
      const double dir = t * c + angle_to_add;
      const int q = static_cast<int>(std::floor(dir * 2.0 / kPi)) % 4;
      const double a = dir - std::floor(dir * 2 / kPi) * kPi / 2;
      const double sw = v * v * std::cos(a) * std::sin(a);
      const double se = v * std::sin(a) * (1.0 - v * std::cos(a));
      const double nw = v * std::cos(a) * (1.0 - v * std::sin(a));
      const double ne = 1.0 - sw - se - nw;
      std::vector<double> layer(cells_.begin() + t * plane, cells_.begin() + (t + 1) * plane);
      layer = turn(layer, q);
      std::vector<double> pad(p * p, 0.0), out(p * p, 0.0);
      for (int j = 0; j < d_; ++j) {
        for (int i = 0; i < d_; ++i) pad[(j + 1) * p + i + 1] = layer[j * d_ + i];
      }
      auto old = [&](int j, int i) { return pad[mod(j, p) * p + mod(i, p)]; };
      for (int j = 0; j < p; ++j) {
        for (int i = 0; i < p; ++i) {
          double s = old(j, i) * ne + old(j, i - 1) * se + old(j - 1, i) * nw;
          s += old(j - 1, i - 1) * sw;
          out[j * p + i] = s;
        }
      }
      for (int j = 0; j < d_; ++j) {
        for (int i = 0; i < d_; ++i) layer[j * d_ + i] = out[(j + 1) * p + i + 1];
      }
      for (int i = 1; i < d_; ++i) layer[i] += out[(d_ + 1) * p + i + 1];
      for (int j = 1; j < d_; ++j) layer[j * d_] += out[(j + 1) * p + d_ + 1];
      layer[0] += out[(d_ + 1) * p + d_ + 1];
      layer = turn(layer, (4 - q) % 4);
      std::copy(layer.begin(), layer.end(), cells_.begin() + t * plane);
    }
  }

  void rotate(double vrot) {
    if (vrot == 0) return;
    const double c = (2.0 * kPi) / t_;
    double weight = std::abs(vrot) / c;
    while (weight > 1) weight -= 1;
    if (weight == 0) weight = 1.0;
    const double sign = vrot < 0 ? -1 : 1;
    int s1 = static_cast<int>(sign * std::floor(std::abs(vrot) / c));
    int s2 = static_cast<int>(sign * std::ceil(std::abs(vrot) / c));
    while (s1 > 0) s1 -= t_;
    while (s2 > 0) s2 -= t_;
    const std::vector<double> old = cells_;
    for (int y = 0; y < d_; ++y) {
      for (int x = 0; x < d_; ++x) {
        for (int k = 0; k < t_; ++k) {
          at(x, y, k) = old[index(x, y, (k - s1) % t_)] * (1.0 - weight) + old[index(x, y, (k - s2) % t_)] * weight;
        }
      }
    }
  }

  double decode(const std::vector<double>& sums, int dim) const {
    double s = 0, c = 0;
    for (int i = 0; i < dim; ++i) {
      s += std::sin(static_cast<double>(i + 1) * 2.0 * kPi / static_cast<double>(dim)) * sums[i];
      c += std::cos(static_cast<double>(i + 1) * 2.0 * kPi / static_cast<double>(dim)) * sums[i];
    }
    double v = std::atan2(s, c) * dim / (2.0 * kPi) - 1.0;
    while (v < 0) v += dim;
    while (v > dim) v -= dim;
    return v;
  }

  void findBest() {
    double max = 0;
    int bx = -1, by = -1, bt = -1;
    for (int t = 0; t < t_; ++t) {
      for (int y = 0; y < d_; ++y) {
        for (int x = 0; x < d_; ++x) {
          if (at(x, y, t) > max) max = at(x, y, t), bx = x, by = y, bt = t;
        }
      }
    }
    if (bx < 0) return;
    std::vector<double> xs(d_, 0.0), ys(d_, 0.0), ts(t_, 0.0);
    for (int k = 0; k < 7; ++k) {
      for (int j = 0; j < 7; ++j) {
        for (int i = 0; i < 7; ++i) {
          const int kw = mod(bt + k - 3, t_), jw = mod(by + j - 3, d_), iw = mod(bx + i - 3, d_);
          const double v = at(iw, jw, kw);
          ts[kw] += v;
          ys[jw] += v;
          xs[iw] += v;
        }
      }
    }
    best_ = {decode(xs, d_), decode(ys, d_), decode(ts, t_)};
  }

  void view(uint32_t id) {
    if (id >= views_.size()) {
      views_.push_back({best_.x, best_.y, best_.theta, o_.vt_active_decay});
    } else {
      View& v = views_[id];
      if (views_.size() < 10 || id < views_.size() - 10) {
        if (id == current_) v.decay += o_.vt_active_decay;
        const double energy = o_.pc_vt_inject_energy * 1.0 / 30.0 * (30.0 - std::exp(1.2 * v.decay));
        if (energy > 0) {
          double th = v.th;
          if (th >= t_) th -= t_;
          const int x = static_cast<int>(v.x), y = static_cast<int>(v.y), t = static_cast<int>(th);
          if (x < d_ && y < d_ && t < t_) at(x, y, t) += energy;
        }
      }
    }
    for (View& v : views_) {
      v.decay -= o_.pc_vt_restore;
      if (v.decay < o_.vt_active_decay) v.decay = o_.vt_active_decay;
    }
    current_ = id;
  }

  PoseCellOptions o_;
  int d_, t_;
  std::vector<double> cells_, excite_, inhibit_;
  Pose2 best_;
  std::vector<View> views_;
  uint32_t current_ = 0;
  bool first_ = true;
};

// Random frames: new, repeated, revisited and blank templates; still,
// slow and reversing odometry, a fraction `fast` of it over one cell a
// frame (negative weights: activity everywhere); turns of a fraction of a
// cell to several cells.
std::vector<FrameInput> randomFrames(uint32_t seed, int n, double fast = 0.1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dts[] = {0.1, 0.25, 0.5};
  std::vector<FrameInput> frames;
  uint32_t learnt = 0, last = 0;
  for (int f = 0; f < n; ++f) {
    FrameInput in;
    in.frame = static_cast<uint32_t>(f);
    const double r = u(rng);
    if (learnt == 0 || r < 0.25) {
      in.template_id = learnt++;
      in.new_template = true;
    } else if (r < 0.55) {
      in.template_id = last;
    } else if (r < 0.8) {
      in.template_id = static_cast<uint32_t>(u(rng) * learnt) % learnt;
    } else {
      in.template_id = kBlank;
    }
    if (in.template_id != kBlank) last = in.template_id;
    in.dt = dts[static_cast<int>(u(rng) * 3) % 3];
    if (u(rng) < 0.9) in.odo.vtrans = u(rng) < fast ? 3.0 * (u(rng) - 0.5) * 2 : 2.0 * (u(rng) - 0.5) * 2;
    if (u(rng) < 0.9) in.odo.vrot = 3.0 * (u(rng) - 0.5) * 2;
    frames.push_back(in);
  }
  return frames;
}

struct DenseCase {
  const char* name;
  PoseCellOptions options;
  double fast = 0.1;
  int frames = 250;
};

std::vector<DenseCase> denseCases() {
  std::vector<DenseCase> cases;
  cases.push_back({"defaults 21x21x36", {}, 0.0, 150});
  PoseCellOptions small;  // the cubes reach across the whole network
  small.pc_dim_xy = 9;
  small.pc_dim_th = 8;
  cases.push_back({"9x9x8", small});
  PoseCellOptions cubes;  // kernels 5 and 3, no global inhibition
  cubes.pc_dim_xy = 12;
  cubes.pc_dim_th = 7;
  cubes.pc_w_e_dim = 5;
  cubes.pc_w_e_var = 1.5;
  cubes.pc_w_i_dim = 3;
  cubes.pc_w_i_var = 0.7;
  cubes.pc_global_inhib = 0;
  cubes.pc_cell_x_size = 0.5;
  cases.push_back({"12x12x7, cubes 5 and 3", cubes});
  PoseCellOptions generic;  // a cube size without its own kernel
  generic.pc_dim_xy = 15;
  generic.pc_dim_th = 10;
  generic.pc_w_e_dim = 9;
  generic.pc_w_e_var = 1.2;
  generic.vt_active_decay = 0.4;
  generic.pc_vt_inject_energy = 0.5;
  cases.push_back({"15x15x10, cube 9", generic});
  return cases;
}

TEST(PoseCellNetwork, EqualsThePlainDenseNetworkBitForBitOnRandomFrames) {
  for (const DenseCase& c : denseCases()) {
    SCOPED_TRACE(c.name);
    DenseNetwork dense(c.options);
    PoseCellNetwork fastest(c.options, PoseCellKernel::kAuto), portable(c.options, PoseCellKernel::kPortable);
    bool differ = false;
    for (const FrameInput& in : randomFrames(7, c.frames, c.fast)) {
      dense.step(in);
      for (PoseCellNetwork* sparse : {&fastest, &portable}) {
        sparse->step(in);
        const Pose2 a = sparse->pose(), b = dense.pose();
        int cells_differ = 0;
        for (size_t i = 0; i < dense.cells().size(); ++i) cells_differ += sparse->activity().cells()[i] != dense.cells()[i];
        if (cells_differ > 0 || a.x != b.x || a.y != b.y || a.theta != b.theta) {
          ADD_FAILURE() << (sparse == &fastest ? "auto" : "portable") << " kernel, frame " << in.frame << ": "
                        << cells_differ << " cells differ; pose " << a.x << ", " << a.y << ", " << a.theta << " vs "
                        << b.x << ", " << b.y << ", " << b.theta;
          differ = true;
        }
      }
      if (differ) break;
    }
  }
}

// ---------------------------------------------------------------- stages

PoseCellOptions defaults() { return {}; }

double sumOf(const PoseCellActivity& a) {
  double s = 0;
  for (const double v : a.cells()) s += v;
  return s;
}

TEST(PoseCellActivity, ExcitationOfOneCellIsTheNormalisedGaussianCube) {
  PoseCellActivity a(defaults());
  a.add(10, 10, 18, 1.0);
  a.excite();
  // var 1, cube 7: the weights are exp(-r^2 / 2) / s^3 with s the 1-D sum.
  double s = 0;
  for (int i = -3; i <= 3; ++i) s += std::exp(-i * i / 2.0);
  const double s3 = s * s * s;
  EXPECT_NEAR(a.at(10, 10, 18), 1.0 / s3, 1e-15);
  EXPECT_NEAR(a.at(11, 10, 18), std::exp(-0.5) / s3, 1e-15);
  EXPECT_NEAR(a.at(10, 8, 19), std::exp(-2.5) / s3, 1e-15);
  EXPECT_NEAR(a.at(13, 13, 21), std::exp(-13.5) / s3, 1e-18);
  EXPECT_EQ(a.at(14, 10, 18), 0.0);
  EXPECT_EQ(a.at(10, 10, 22), 0.0);
  EXPECT_NEAR(sumOf(a), 1.0, 1e-14);
}

TEST(PoseCellActivity, ExcitationAcrossTheSeamsEqualsTheShiftedExcitation) {
  PoseCellActivity centre(defaults()), corner(defaults());
  centre.add(10, 10, 18, 0.7);
  corner.add(0, 20, 35, 0.7);
  centre.excite();
  corner.excite();
  // corner = centre shifted by (-10, +10, +17), wrapping in every dimension.
  int compared = 0;
  for (int t = 0; t < 36; ++t) {
    for (int y = 0; y < 21; ++y) {
      for (int x = 0; x < 21; ++x) {
        ASSERT_EQ(corner.at((x + 11) % 21, (y + 10) % 21, (t + 17) % 36), centre.at(x, y, t));
        compared += centre.at(x, y, t) != 0;
      }
    }
  }
  EXPECT_EQ(compared, 7 * 7 * 7);
}

TEST(PoseCellActivity, InhibitionSubtractsItsOwnSpreadSoTheTotalVanishes) {
  PoseCellActivity a(defaults());
  a.add(10, 10, 18, 1.0);
  a.inhibit();
  double s = 0;  // var 2, cube 5
  for (int i = -2; i <= 2; ++i) s += std::exp(-i * i / 8.0);
  EXPECT_NEAR(a.at(10, 10, 18), 1.0 - 1.0 / (s * s * s), 1e-15);
  EXPECT_NEAR(a.at(12, 10, 18), -std::exp(-0.5) / (s * s * s), 1e-15);
  EXPECT_NEAR(sumOf(a), 0.0, 1e-15);

  PoseCellActivity b(defaults());
  std::mt19937 rng(3);
  for (int i = 0; i < 40; ++i) b.add(rng() % 21, rng() % 21, rng() % 36, 0.01 * (rng() % 100));
  const double before = sumOf(b);
  b.excite();
  EXPECT_NEAR(sumOf(b), before, 1e-12);  // excitation conserves
  b.inhibit();
  EXPECT_NEAR(sumOf(b), 0.0, 1e-12);
}

TEST(PoseCellActivity, GlobalInhibitionSubtractsAndClipsAtZero) {
  PoseCellActivity a(defaults());  // pc_global_inhib 0.00002
  a.add(1, 2, 3, 0.5);
  a.add(4, 5, 6, 0.00001);
  a.add(7, 8, 9, 0.00002);
  a.add(10, 11, 12, -0.1);
  a.globalInhibit();
  EXPECT_EQ(a.at(1, 2, 3), 0.5 - 0.00002);
  EXPECT_EQ(a.at(4, 5, 6), 0.0);
  EXPECT_EQ(a.at(7, 8, 9), 0.0);
  EXPECT_EQ(a.at(10, 11, 12), 0.0);
}

TEST(PoseCellActivity, NormaliseDividesByTheTotalAndLeavesAnEmptyNetworkAlone) {
  PoseCellActivity a(defaults());
  a.add(0, 0, 0, 1.0);
  a.add(20, 20, 35, 3.0);
  EXPECT_EQ(a.normalise(), 4.0);
  EXPECT_EQ(a.at(0, 0, 0), 0.25);
  EXPECT_EQ(a.at(20, 20, 35), 0.75);
  PoseCellActivity empty(defaults());
  EXPECT_EQ(empty.normalise(), 0.0);
  EXPECT_EQ(sumOf(empty), 0.0);
}

// Mean displacement of the activity from (x0, y0), unwrapped.
void meanShift(const PoseCellActivity& a, int x0, int y0, double& dx, double& dy, double& total) {
  const int d = a.dimXy();
  dx = dy = total = 0;
  for (int t = 0; t < a.dimTh(); ++t) {
    for (int y = 0; y < d; ++y) {
      for (int x = 0; x < d; ++x) {
        const double v = a.at(x, y, t);
        dx += v * (((x - x0 + d + d / 2) % d) - d / 2);
        dy += v * (((y - y0 + d + d / 2) % d) - d / 2);
        total += v;
      }
    }
  }
}

TEST(PoseCellActivity, TranslationMovesEachLayerAlongItsHeadingAcrossTheSeams) {
  // OpenRatSLAM's heading convention: layer t moves along (sin a, cos a)
  // in (x, y), a = t * 2 pi / 36; backwards for a negative speed.
  // Off the middle row and column too, where a mirrored layer would
  // read the same cells as a turned one.
  for (const auto& [x0, y0] : {std::pair{10, 10}, {20, 4}, {0, 13}, {6, 0}}) {
    for (int t = 0; t < 36; ++t) {
      for (const double v : {0.3, -0.3, 0.9}) {
        SCOPED_TRACE("x0 " + std::to_string(x0) + " y0 " + std::to_string(y0) + " layer " + std::to_string(t) +
                     " v " + std::to_string(v));
        PoseCellActivity a(defaults());
        a.add(x0, y0, t, 1.0);
        a.translate(v);
        double dx, dy, total;
        meanShift(a, x0, y0, dx, dy, total);
        const double h = t * 2 * kPi / 36;
        EXPECT_NEAR(dx, v * std::sin(h), 1e-12);
        EXPECT_NEAR(dy, v * std::cos(h), 1e-12);
        EXPECT_NEAR(total, 1.0, 1e-12);
      }
    }
  }
}

TEST(PoseCellActivity, TranslationByOneCellAlongAnAxisShiftsExactlyAndWraps) {
  PoseCellActivity a(defaults());
  a.add(5, 10, 0, 1.0);  // layer 0 heads towards +y
  a.add(7, 20, 0, 0.5);
  a.translate(1.0);
  EXPECT_EQ(a.at(5, 11, 0), 1.0);
  EXPECT_EQ(a.at(5, 10, 0), 0.0);
  EXPECT_EQ(a.at(7, 0, 0), 0.5);  // across the seam
  EXPECT_EQ(a.at(7, 20, 0), 0.0);
  a.translate(-1.0);
  EXPECT_EQ(a.at(5, 10, 0), 1.0);
  EXPECT_EQ(a.at(7, 20, 0), 0.5);
}

TEST(PoseCellActivity, TranslationLosesWhatACornerCellSendsThroughTheOppositeCorner) {
  // OpenRatSLAM folds the far row and column back onto row and column 0
  // except at their ends: a cell at (0, 20) heading +y keeps 1 - v and its v
  // never reaches (0, 0). One cell further in, nothing is lost.
  PoseCellActivity a(defaults());
  a.add(0, 20, 0, 1.0);
  a.translate(0.25);
  EXPECT_EQ(a.at(0, 20, 0), 0.75);
  EXPECT_EQ(a.at(0, 0, 0), 0.0);
  EXPECT_EQ(sumOf(a), 0.75);
  PoseCellActivity b(defaults());
  b.add(1, 20, 0, 1.0);
  b.translate(0.25);
  EXPECT_EQ(b.at(1, 20, 0), 0.75);
  EXPECT_EQ(b.at(1, 0, 0), 0.25);
}

TEST(PoseCellActivity, RotationShiftsTheLayersByTheTurnInCells) {
  const double c = 2 * kPi / 36;
  PoseCellActivity a(defaults());
  a.add(10, 10, 5, 1.0);
  a.rotate(0.3 * c);
  EXPECT_NEAR(a.at(10, 10, 5), 0.7, 1e-12);
  EXPECT_NEAR(a.at(10, 10, 6), 0.3, 1e-12);

  PoseCellActivity b(defaults());
  b.add(10, 10, 5, 1.0);
  b.rotate(-1.3 * c);
  EXPECT_NEAR(b.at(10, 10, 4), 0.7, 1e-12);
  EXPECT_NEAR(b.at(10, 10, 3), 0.3, 1e-12);
  EXPECT_EQ(b.at(10, 10, 5), 0.0);

  PoseCellActivity w(defaults());
  w.add(3, 4, 35, 1.0);
  w.rotate(0.5 * c);  // across the seam
  EXPECT_NEAR(w.at(3, 4, 35), 0.5, 1e-12);
  EXPECT_NEAR(w.at(3, 4, 0), 0.5, 1e-12);

  PoseCellActivity whole(defaults());
  whole.add(3, 4, 34, 1.0);
  whole.rotate(2 * c);  // two whole cells: OpenRatSLAM's weight is 1, not 0
  EXPECT_EQ(whole.at(3, 4, 0), 1.0);

  PoseCellActivity turn(defaults()), part(defaults());
  turn.add(3, 4, 10, 1.0);
  part.add(3, 4, 10, 1.0);
  turn.rotate(-(2 * kPi + 0.25 * c));  // a full turn more changes nothing
  part.rotate(-0.25 * c);
  for (int t = 0; t < 36; ++t) EXPECT_NEAR(turn.at(3, 4, t), part.at(3, 4, t), 1e-9) << t;
}

double circular(double a, double b, double dim) {
  const double d = std::fmod(std::abs(a - b), dim);
  return std::min(d, dim - d);
}

TEST(PoseCellActivity, FindBestIsTheCircularMeanAroundTheMostActiveCell) {
  for (const auto& [x, y, t] : {std::tuple{10, 10, 18}, {0, 0, 0}, {20, 20, 35}, {3, 17, 1}}) {
    PoseCellActivity a(defaults());
    a.add(x, y, t, 0.4);
    Pose2 best;
    ASSERT_TRUE(a.findBest(best));
    EXPECT_NEAR(circular(best.x, x, 21), 0.0, 1e-12) << best.x;  // 0 may come out as 21 - 1e-15
    EXPECT_NEAR(circular(best.y, y, 21), 0.0, 1e-12) << best.y;
    EXPECT_NEAR(circular(best.theta, t, 36), 0.0, 1e-12) << best.theta;
    EXPECT_GE(best.x, 0.0);
    EXPECT_LE(best.x, 21.0);
  }
  PoseCellActivity pair(defaults());  // two equal cells across the x seam
  pair.add(0, 5, 7, 0.5);
  pair.add(20, 5, 7, 0.5);
  Pose2 best;
  ASSERT_TRUE(pair.findBest(best));
  EXPECT_NEAR(best.x, 20.5, 1e-12);
  EXPECT_NEAR(best.y, 5, 1e-12);

  // 1 at x = 10 and 0.5 at 13 (inside the +-3 window): their circular mean;
  // 0.5 at 14 (outside) is ignored.
  PoseCellActivity near(defaults()), far(defaults());
  near.add(10, 10, 18, 1.0);
  near.add(13, 10, 18, 0.5);
  far.add(10, 10, 18, 1.0);
  far.add(14, 10, 18, 0.5);
  const double a1 = 11 * 2 * kPi / 21, a2 = 14 * 2 * kPi / 21;
  const double mean =
      std::atan2(std::sin(a1) + 0.5 * std::sin(a2), std::cos(a1) + 0.5 * std::cos(a2)) * 21 / (2 * kPi) - 1 + 21;
  ASSERT_TRUE(near.findBest(best));
  EXPECT_NEAR(best.x, mean, 1e-12);
  EXPECT_GT(best.x, 10.9);  // the circular mean: a little short of the linear 11
  EXPECT_LT(best.x, 11.0);
  ASSERT_TRUE(far.findBest(best));
  EXPECT_NEAR(best.x, 10.0, 1e-12);

  PoseCellActivity tie(defaults());  // equal maxima far apart: the first in index order wins
  tie.add(12, 5, 7, 0.5);
  tie.add(2, 5, 7, 0.5);
  ASSERT_TRUE(tie.findBest(best));
  EXPECT_NEAR(best.x, 2.0, 1e-12);

  PoseCellActivity empty(defaults());
  best = {1, 2, 3};
  EXPECT_FALSE(empty.findBest(best));
  EXPECT_EQ(best.x, 1);
}

TEST(PoseCellActivity, ImageSumsOverThetaXAcrossYDownMaximum255) {
  PoseCellActivity a(defaults());
  a.add(3, 5, 0, 1.0);
  a.add(3, 5, 30, 1.0);
  a.add(7, 2, 4, 1.0);
  const cv::Mat1b img = a.image();
  ASSERT_EQ(img.rows, 21);
  ASSERT_EQ(img.cols, 21);
  EXPECT_EQ(img(5, 3), 255);
  EXPECT_EQ(img(2, 7), 128);  // 127.5, rounded to even
  EXPECT_EQ(cv::countNonZero(img), 2);
  EXPECT_EQ(cv::countNonZero(PoseCellActivity(defaults()).image()), 0);
}

TEST(PoseCellActivity, AssignReplacesEveryCellAndItsBookkeeping) {
  PoseCellActivity a(defaults()), b(defaults());
  std::vector<double> cells(21 * 21 * 36, 0.0);
  cells[a.index(20, 0, 35)] = 0.25;
  cells[a.index(0, 20, 0)] = 0.75;
  a.add(10, 10, 10, 5.0);
  a.assign(cells);
  b.add(20, 0, 35, 0.25);
  b.add(0, 20, 0, 0.75);
  for (PoseCellActivity* n : {&a, &b}) {
    n->excite();
    n->inhibit();
    n->translate(0.4);
    n->rotate(0.3);
  }
  EXPECT_EQ(a.cells(), b.cells());
  EXPECT_THROW(a.assign(std::vector<double>(7)), Error);
}

// --------------------------------------------------------------- network

FrameInput frame(uint32_t f, uint32_t id, bool is_new, double vtrans = 0, double vrot = 0, double dt = 0.1) {
  FrameInput in;
  in.frame = f;
  in.template_id = id;
  in.new_template = is_new;
  in.odo.vtrans = vtrans;
  in.odo.vrot = vrot;
  in.dt = dt;
  return in;
}

TEST(PoseCellNetwork, StartsWithOneCellInTheMiddleAndTheFirstFrameOnlySeesTheView) {
  PoseCellNetwork net(defaults());
  EXPECT_EQ(net.name(), "posecells");
  EXPECT_EQ(net.pose().x, 10);
  EXPECT_EQ(net.pose().y, 10);
  EXPECT_EQ(net.pose().theta, 18);
  EXPECT_EQ(net.activity().at(10, 10, 18), 1.0);
  net.step(frame(0, 0, true, 2.0, 1.0));  // OpenRatSLAM drops the first odometry
  EXPECT_EQ(net.activity().at(10, 10, 18), 1.0);
  EXPECT_EQ(sumOf(net.activity()), 1.0);
  EXPECT_EQ(net.numTemplates(), 1u);
  net.step(frame(1, 0, false, 2.0, 1.0));
  EXPECT_NE(net.activity().at(10, 10, 18), 1.0);
  EXPECT_GT(net.pose().theta, 18.1);

  PoseCellOptions o;
  o.pc_dim_xy = 30;
  o.pc_dim_th = 35;
  PoseCellNetwork even(o);
  EXPECT_EQ(even.pose().x, 15);
  EXPECT_EQ(even.pose().theta, 17);
}

double energy(double decay) { return 0.15 / 30.0 * (30.0 - std::exp(1.2 * decay)); }

TEST(PoseCellNetwork, RecognisedTemplatesInjectWithDecayExceptTheTenNewest) {
  PoseCellNetwork net(defaults());
  uint32_t f = 0;
  for (uint32_t id = 0; id < 12; ++id) {  // standing still: every template at the centre
    net.step(frame(f++, id, true));
    EXPECT_NEAR(sumOf(net.activity()), 1.0, 1e-12) << id;  // learning injects nothing
  }
  struct Expect {
    uint32_t id;
    double total, decay;  // after the frame
  };
  const Expect expected[] = {
      {0, 1 + energy(1.0), 1.0},     // not the previous template: decay stays at its floor
      {0, 1 + energy(2.0), 1.95},    // repeated: decay 2, then recovers 0.05
      {0, 1.0, 2.9},                 // decay 2.95: exp(3.54) > 30, no energy
      {kBlank, 1.0, 2.9},            // no view: no recovery
      {1, 1 + energy(1.0), 2.85},    // another template; template 0 recovers
      {2, 1.0, 2.8},                 // 2 >= 12 - 10: one of the ten newest
      {11, 1.0, 2.75},
      {1, 1 + energy(1.0), 2.7},
  };
  for (const Expect& e : expected) {
    net.step(frame(f++, e.id, false));
    EXPECT_NEAR(sumOf(net.activity()), e.total, 1e-12) << "frame " << f - 1;
    EXPECT_NEAR(net.templateDecay(0), e.decay, 1e-12) << "frame " << f - 1;
    if (e.id != kBlank) {
      EXPECT_NEAR(net.templateDecay(e.id), e.id == 0 ? e.decay : 1.0, 1e-12);
    }
  }
  // 34 more views take template 0 from 2.7 down to 1.0, where it stays.
  for (int i = 0; i < 40; ++i) net.step(frame(f++, i % 2 == 0 ? 5 : 6, false));
  EXPECT_EQ(net.templateDecay(0), 1.0);
  net.step(frame(f++, 0, false));
  EXPECT_NEAR(sumOf(net.activity()), 1 + energy(1.0), 1e-12);
}

TEST(PoseCellNetwork, WithFewerThanTenTemplatesEvenTheNewestInjects) {
  PoseCellNetwork net(defaults());
  for (uint32_t id = 0; id < 3; ++id) net.step(frame(id, id, true));
  net.step(frame(3, 1, false));
  EXPECT_NEAR(sumOf(net.activity()), 1 + energy(1.0), 1e-12);
  net.step(frame(4, 2, false));  // the newest
  EXPECT_NEAR(sumOf(net.activity()), 1 + energy(1.0), 1e-12);
}

TEST(PoseCellNetwork, InjectionGoesToTheCellWhereTheTemplateWasLearnt) {
  // Learn template 0 where the packet is after moving, move on, then show
  // template 0 to one network and nothing to its twin: they differ by the
  // energy at that one cell.
  PoseCellNetwork net(defaults()), twin(defaults());
  std::vector<FrameInput> frames = {frame(0, kBlank, false)};
  for (uint32_t f = 1; f < 8; ++f) frames.push_back(frame(f, kBlank, false, 10.0, 0.3));
  frames.push_back(frame(8, 0, true, 10.0, 0.3));
  for (uint32_t f = 9; f < 20; ++f) frames.push_back(frame(f, f - 8, true, 10.0, 0.3));
  Pose2 learnt;
  for (const FrameInput& in : frames) {
    net.step(in);
    twin.step(in);
    if (in.frame == 8) learnt = net.pose();
  }
  net.step(frame(20, 0, false, 10.0, 0.3));
  twin.step(frame(20, kBlank, false, 10.0, 0.3));
  const int x = static_cast<int>(learnt.x), y = static_cast<int>(learnt.y), t = static_cast<int>(learnt.theta);
  EXPECT_GT(net.distance(learnt, net.pose()), 5.0);  // the packet has moved on
  int differ = 0;
  for (size_t i = 0; i < twin.activity().cells().size(); ++i) {
    differ += net.activity().cells()[i] != twin.activity().cells()[i];
  }
  EXPECT_EQ(differ, 1);
  EXPECT_NEAR(net.activity().at(x, y, t) - twin.activity().at(x, y, t), energy(1.0), 1e-15);
}

// OpenRatSLAM's PosecellNetwork (davidmball/ratslam, built outside the
// project with a driver calling on_odo, skipped at frame 0, then
// on_view_template for each frame) on an outward leg learning templates, a
// turn on the spot, a return leg recognising them in reverse and a reverse
// drive repeating template 0.
struct ReplayFrame {
  int id;
  double vtrans, vrot, dt;
  double x, y, th;
};
// clang-format off
const ReplayFrame kReplay[] = {
    {0, 1.5, 0.1, 0.5, 10, 10, 18},
    {-1, 1.5, 0.1, 0.5, 9.9999999999999982, 9.2545636778530636, 18.286034741556875},
    {1, 1.5, 0.1, 0.5, 9.9675920984031965, 8.4994526941544617, 18.558909187990508},
    {-1, 1.5, 0.1, 0.5, 9.9024558188601333, 7.746836656455379, 18.826097453970057},
    {2, 1.5, 0.1, 0.5, 9.8095621725883699, 7.0038929398874146, 19.090202028870486},
    {-1, 1.5, 0.1, 0.5, 9.6924088679273908, 6.2564827736589681, 19.341596395569855},
    {3, 1.5, 0.1, 0.5, 9.5533184099164377, 5.5075844716442246, 19.580344436219768},
    {-1, 1.5, 0.1, 0.5, 9.3695809930793192, 4.7919864070098619, 19.846173946197133},
    {4, 1.5, 0.1, 0.5, 9.1638451892678674, 4.0729643093479906, 20.098099629313374},
    {-1, 1.5, 0.1, 0.5, 8.9322045256614313, 3.3598653979490081, 20.344910156474114},
    {5, 1.5, 0.1, 0.5, 8.6814874522115559, 2.6613522845249631, 20.584867331207541},
    {-1, 1.5, 0.1, 0.5, 8.3773164915289797, 1.9817750468208981, 20.856552464137216},
    {6, 1.5, 0.1, 0.5, 8.0540836681342913, 1.3104551287562813, 21.110233331881076},
    {-1, 1.5, 0.1, 0.5, 7.7065973486138173, 0.65377136518776791, 21.362290732102117},
    {7, 1.5, 0.1, 0.5, 7.3023948713319644, 0.028848233289370917, 21.627234488387955},
    {-1, 1.5, 0.1, 0.5, 6.8901615500474316, 20.413407333357235, 21.891311375808861},
    {8, 1.5, 0.1, 0.5, 6.4206639375787802, 19.827486102909891, 22.158861912631817},
    {-1, 1.5, 0.1, 0.5, 5.9615672163043261, 19.259759775820868, 22.411400111856899},
    {9, 1.5, 0.1, 0.5, 5.4280933452159195, 18.727407506743852, 22.686830493494107},
    {-1, 1.5, 0.1, 0.5, 4.907972493146123, 18.210715879095407, 22.95631946506083},
    {10, 1.5, 0.1, 0.5, 4.3311863744171344, 17.729818185458715, 23.231204510198836},
    {-1, 1.5, 0.1, 0.5, 3.7619816399688899, 17.266602852843931, 23.49134877183932},
    {11, 1.5, 0.1, 0.5, 3.1304908713048754, 16.858258962875439, 23.777106709485356},
    {-1, 1.5, 0.1, 0.5, 2.5122688654155088, 16.457630030530392, 24.054463101958866},
    {-1, 0.0, 1.25, 0.5, 2.4865539793288676, 16.475489494532113, 27.627335166140448},
    {-1, 0.0, 1.25, 0.5, 2.4831895175927174, 16.478940332926321, 31.215438147280249},
    {-1, 0.0, 1.25, 0.5, 2.4837741570630634, 16.477634931476263, 34.804861235584006},
    {-1, 0.0, 1.25, 0.5, 2.4789090760627883, 16.480573193290734, 2.3892719169984291},
    {-1, 0.0, 1.25, 0.5, 2.479189749401784, 16.479555533413702, 5.978564515606358},
    {-1, 0.0, 1.25, 0.5, 2.4778794426610382, 16.479662134410034, 9.5774949039433945},
    {-1, 0.0, 1.25, 0.5, 2.47918780679777, 16.478995978135025, 13.15061862993573},
    {-1, 0.0, 1.25, 0.5, 2.4781872846600046, 16.48027521696465, 16.745174516408969},
    {11, 1.5, -0.05, 0.5, 2.6369176252600504, 15.76099377280663, 16.612994512437222},
    {11, 1.5, -0.05, 0.5, 2.7996473549873491, 15.032200795936937, 16.49762524096754},
    {10, 1.5, -0.05, 0.5, 2.9707209040198275, 14.296734078456273, 16.375167192766433},
    {10, 1.5, -0.05, 0.5, 3.1436208275597588, 13.564383672809413, 16.271616549283657},
    {9, 1.5, -0.05, 0.5, 3.3247815969416568, 12.843114061076118, 16.16529437719948},
    {9, 1.5, -0.05, 0.5, 3.5318504464648299, 12.124060157455041, 16.05894658626341},
    {8, 1.5, -0.05, 0.5, 3.743590542201181, 11.399011168830983, 15.948198210589215},
    {8, 1.5, -0.05, 0.5, 3.9663566978294522, 10.688272782137075, 15.839885274937739},
    {7, 1.5, -0.05, 0.5, 4.1964943576117362, 9.9815390995701758, 15.738738542489077},
    {7, 1.5, -0.05, 0.5, 4.4390488055173511, 9.2786526319765059, 15.633965161786687},
    {6, 1.5, -0.05, 0.5, 4.7283965081289638, 8.5791501666730241, 15.51506774426997},
    {6, 1.5, -0.05, 0.5, 5.0049638069769422, 7.8863860067863207, 15.40260675775566},
    {5, 1.5, -0.05, 0.5, 5.2951676051604242, 7.2047073360813894, 15.286434689687386},
    {5, 1.5, -0.05, 0.5, 5.6325407037070487, 6.5310665847166343, 15.16477166392805},
    {4, 1.5, -0.05, 0.5, 5.9475590086724068, 5.8622072570101453, 15.051802665808154},
    {4, 1.5, -0.05, 0.5, 6.2771817015014753, 5.1965475348306223, 14.940938411080044},
    {3, 1.5, -0.05, 0.5, 6.6588925183469314, 4.5433377769598167, 14.81817600994663},
    {3, 1.5, -0.05, 0.5, 7.0166925900383195, 3.8923634398024927, 14.706641916085948},
    {2, 1.5, -0.05, 0.5, 7.387988164171416, 3.2535195706567785, 14.595356658438147},
    {2, 1.5, -0.05, 0.5, 7.8156468981225622, 2.6286443536871302, 14.468875194072043},
    {1, 1.5, -0.05, 0.5, 8.2121689938258768, 2.0064574939886719, 14.349207119295691},
    {1, 1.5, -0.05, 0.5, 8.67149345269398, 1.3962635444579869, 14.221856625103694},
    {0, 1.5, -0.05, 0.5, 9.0077924321681575, 6.8824336235721031, 17.795880221200697},
    {0, 1.5, -0.05, 0.5, 9.4726797000950977, 7.8341380795810895, 17.759743743708142},
    {0, -0.75, 0.0, 0.25, 9.7628768296030373, 9.1988158291780735, 17.884620037346792},
    {0, -0.75, 0.0, 0.25, 9.759564606050219, 9.3743468156471934, 17.885221493756482},
    {0, -0.75, 0.0, 0.25, 9.7478141314049207, 9.5158056482002795, 17.883262052269203},
    {0, -0.75, 0.0, 0.25, 9.7350534412521661, 9.6487840604106587, 17.883007519195722},
    {0, -0.75, 0.0, 0.25, 9.7246368326693293, 9.7860777068051483, 17.884862379441334},
    {0, -0.75, 0.0, 0.25, 9.7166279921039891, 9.9358157568246455, 17.886877930399894},
};
// clang-format on

TEST(PoseCellNetwork, ReproducesOpenRatSlamOnAReplayedLoop) {
  for (const PoseCellKernel kernel : {PoseCellKernel::kAuto, PoseCellKernel::kPortable}) {
    PoseCellNetwork net(defaults(), kernel);
    uint32_t f = 0;
    for (const ReplayFrame& r : kReplay) {
      const uint32_t id = r.id < 0 ? kBlank : static_cast<uint32_t>(r.id);
      net.step(frame(f, id, id != kBlank && id == net.numTemplates(), r.vtrans, r.vrot, r.dt));
      // Equal bit for bit on the machine that recorded them; the margin is
      // for another libm's last bits.
      EXPECT_NEAR(net.pose().x, r.x, 1e-9) << "frame " << f;
      EXPECT_NEAR(net.pose().y, r.y, 1e-9) << "frame " << f;
      EXPECT_NEAR(net.pose().theta, r.th, 1e-9) << "frame " << f;
      ++f;
    }
  }
}

TEST(PoseCellNetwork, DistanceIsTheNormOfTheWrapAroundDifferences) {
  PoseCellNetwork net(defaults());  // 21 x 21 x 36
  auto d = [&](Pose2 a, Pose2 b) { return net.distance(a, b); };
  EXPECT_DOUBLE_EQ(d({0, 0, 0}, {20, 0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(d({0, 0, 0}, {0, 0, 35}), 1.0);
  EXPECT_DOUBLE_EQ(d({0, 0, 0}, {10, 0, 0}), 10.0);
  EXPECT_DOUBLE_EQ(d({0, 0, 0}, {11, 0, 0}), 10.0);
  EXPECT_DOUBLE_EQ(d({0.5, 20.5, 1}, {20.5, 0.5, 35}), std::sqrt(6.0));
  EXPECT_DOUBLE_EQ(d({1, 2, 3}, {4, 6, 3}), 5.0);
  EXPECT_DOUBLE_EQ(d({4, 6, 30}, {1, 2, 3}), d({1, 2, 3}, {4, 6, 30}));
  EXPECT_DOUBLE_EQ(d({4, 6, 30}, {4, 6, 30}), 0.0);
}

TEST(PoseCellNetwork, BadFramesAreInputErrorsThatChangeNothing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PoseCellNetwork net(defaults()), twin(defaults());
  for (PoseCellNetwork* n : {&net, &twin}) {
    n->step(frame(0, 0, true));
    n->step(frame(1, 1, true, 1.0, 0.2));
  }
  const FrameInput bad[] = {
      frame(2, 0, false, nan),        frame(2, 0, false, 0, inf), frame(2, 0, false, 1, 0, -0.1),
      frame(2, 0, false, 1, 0, nan),  frame(2, 999, false),     frame(2, 3, true),
      frame(2, 1, true),              frame(2, 2, false),         frame(2, kBlank, true),
      frame(2, 0, false, 1e300, 0, 1e10),
  };
  for (const FrameInput& in : bad) {
    try {
      net.step(in);
      ADD_FAILURE() << "accepted template " << in.template_id << " vtrans " << in.odo.vtrans << " dt " << in.dt;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(net.numTemplates(), 2u);
  net.step(frame(2, 2, true, 1.0, 0.2));
  twin.step(frame(2, 2, true, 1.0, 0.2));
  EXPECT_EQ(net.activity().cells(), twin.activity().cells());
}

TEST(PoseCellNetwork, ActivityThatDiesOutIsAConfigErrorNamingGlobalInhibition) {
  PoseCellOptions o;
  o.pc_global_inhib = 1.0;
  PoseCellNetwork net(o);
  net.step(frame(0, 0, true));
  try {
    net.step(frame(1, 0, false));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("pc_global_inhib"), std::string::npos) << e.what();
  }
}

TEST(PoseCellNetwork, SameFramesGiveTheSameBytes) {
  PoseCellNetwork a(defaults()), b(defaults());
  for (const FrameInput& in : randomFrames(11, 120)) {
    a.step(in);
    b.step(in);
  }
  ASSERT_EQ(a.activity().cells().size(), b.activity().cells().size());
  EXPECT_EQ(std::memcmp(a.activity().cells().data(), b.activity().cells().data(),
                        a.activity().cells().size() * sizeof(double)),
            0);
  const Pose2 pa = a.pose(), pb = b.pose();
  EXPECT_EQ(std::memcmp(&pa, &pb, sizeof(Pose2)), 0);
}

// --------------------------------------------------------------- options

TEST(PoseCellOptions, DefaultsAndKeysAreOpenRatSlams) {
  const Json openratslam = Json::parse(R"({"pc_dim_xy": 21, "pc_dim_th": 36, "pc_w_e_dim": 7, "pc_w_e_var": 1,
      "pc_w_i_dim": 5, "pc_w_i_var": 2, "pc_global_inhib": 0.00002, "pc_vt_inject_energy": 0.15,
      "pc_cell_x_size": 1.0, "vt_active_decay": 1.0, "pc_vt_restore": 0.05})");
  const auto backend = Backend::create("posecells", Json::object(), "test");
  EXPECT_EQ(backend->name(), "posecells");
  EXPECT_EQ(backend->resolvedOptions(), openratslam);
  Json changed = openratslam;
  changed["pc_dim_xy"] = 30;
  changed["pc_vt_restore"] = 0.1;
  EXPECT_EQ(Backend::create("posecells", changed, "test")->resolvedOptions(), changed);
  EXPECT_EQ(Backend::create("posecells", changed, "test")->image().cols, 30);
}

TEST(PoseCellOptions, NonsenseIsAConfigErrorNamingTheKey) {
  const std::pair<const char*, const char*> bad[] = {
      {R"({"pc_dim_xy": 5})", "pc_dim_xy"},            // smaller than the excitation cube
      {R"({"pc_dim_th": 6})", "pc_dim_th"},
      {R"({"pc_dim_xy": 0})", "pc_dim_xy"},
      {R"({"pc_dim_xy": 5000})", "pc_dim_xy"},
      {R"({"pc_dim_xy": 4096, "pc_dim_th": 36})", "pc_dim_th"},  // too many cells
      {R"({"pc_w_e_dim": 6})", "pc_w_e_dim"},          // even: no centre
      {R"({"pc_w_i_dim": 0})", "pc_w_i_dim"},
      {R"({"pc_w_i_dim": 9, "pc_dim_xy": 7})", "pc_dim_xy"},
      {R"({"pc_w_e_var": 0})", "pc_w_e_var"},
      {R"({"pc_w_i_var": -2})", "pc_w_i_var"},
      {R"({"pc_cell_x_size": 0})", "pc_cell_x_size"},
      {R"({"pc_cell_x_size": -1})", "pc_cell_x_size"},
      {R"({"pc_global_inhib": -0.1})", "pc_global_inhib"},
      {R"({"pc_vt_inject_energy": -1})", "pc_vt_inject_energy"},
      {R"({"vt_active_decay": -0.5})", "vt_active_decay"},
      {R"({"pc_vt_restore": -0.05})", "pc_vt_restore"},
      {R"({"pc_dim_z": 3})", "pc_dim_z"},
      {R"({"pc_dim_xy": 21.5})", "pc_dim_xy"},
  };
  for (const auto& [text, key] : bad) {
    const Json j = Json::parse(text);
    try {
      optionsFromJson<PoseCellOptions>(j, "posecells");
      ADD_FAILURE() << text << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kConfig);
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << text << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  for (double PoseCellOptions::*field : {&PoseCellOptions::pc_w_e_var, &PoseCellOptions::pc_global_inhib,
                                         &PoseCellOptions::pc_cell_x_size, &PoseCellOptions::pc_vt_restore}) {
    PoseCellOptions o;
    o.*field = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(o.check("posecells"), Error);
    EXPECT_THROW(PoseCellNetwork{o}, Error);
  }
  PoseCellOptions tight;  // the smallest network the cubes allow
  tight.pc_dim_xy = 7;
  tight.pc_dim_th = 7;
  EXPECT_NO_THROW(tight.check("posecells"));
}

}  // namespace
}  // namespace ratvision::slam
