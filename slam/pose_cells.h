#pragma once

// RatSLAM's pose cell network (Milford et al. 2004) with OpenRatSLAM's
// formulas and arithmetic (Ball et al. 2013, src/ratslam/posecell_network.cpp):
// a 3-D continuous attractor network of pc_dim_xy x pc_dim_xy x pc_dim_th
// cells that wraps in all three dimensions. The activity is mostly zero, so
// every stage visits only the coordinates where activity can be, in the order
// OpenRatSLAM's dense loops add things up: the results equal its dense
// network bit for bit (tests/slam/pose_cells_test.cpp checks both).
//
// Per frame, as OpenRatSLAM's pose cell node sees one camera frame: its
// odometry callback first (local excitation, local inhibition, global
// inhibition, normalisation, path integration, find best), then its view
// template callback (learn or inject). The visual odometry node answers
// before the local view node, whose comparison with every template is the
// slower one, and ROS runs the callbacks in arrival order. The node drops the
// first odometry message (it has no earlier time stamp to take dt from), so
// the first step() only sees the view. pose() is the best cell after this
// frame's path integration; an injection acts on the next frame's dynamics.
//
// OpenRatSLAM's quirks that are reproduced (not fixed):
// - A heading layer th moves along (sin a, cos a) in (x, y), a = th * 2 pi /
//   pc_dim_th: heading 0 moves towards +y, a quarter turn towards +x.
// - Path integration spreads each cell over at most one neighbour in x and
//   y: vtrans * dt / pc_cell_x_size above 1 gives negative weights.
// - Path integration loses the share that a corner cell of the x-y plane
//   passes across a seam to the adjacent corner, when that corner is the
//   first cell of the layer turned for its heading (OpenRatSLAM folds the far
//   row and column back except their ends); the next normalisation restores
//   the total.
// - A recognised template injects unless it is one of the 10 most recently
//   learnt; while fewer than 10 templates exist every template injects
//   (OpenRatSLAM's unsigned `size - 10` wraps around).
// - The energy is pc_vt_inject_energy / 30 * (30 - exp(1.2 * decay)),
//   nothing when that is not positive; decay grows by vt_active_decay when
//   the template is the one of the previous view, every template's decay
//   falls by pc_vt_restore per view, never below vt_active_decay.
// A blank frame (no template) is a frame without a view message: no
// injection and no decay recovery.

#include <cstdint>
#include <string>
#include <vector>

#include "slam/backend.h"

namespace ratvision::slam {

/// Pose cell options, named and defaulted as OpenRatSLAM's constructor reads
/// them. (Its exp_delta_pc_threshold belongs to the experience map here.)
struct PoseCellOptions {
  int pc_dim_xy = 21;               // cells along x and along y
  int pc_dim_th = 36;               // cells along theta (2 pi / pc_dim_th each)
  int pc_w_e_dim = 7;               // local excitation cube side, cells (odd)
  double pc_w_e_var = 1.0;          // excitation Gaussian width, cells (enters as the standard deviation)
  int pc_w_i_dim = 5;               // local inhibition cube side, cells (odd)
  double pc_w_i_var = 2.0;          // inhibition Gaussian width, cells
  double pc_global_inhib = 0.00002;  // subtracted from every cell each frame, clipped at zero
  double pc_vt_inject_energy = 0.15;  // energy a recognised template injects at decay 0 (times 29/30)
  double pc_cell_x_size = 1.0;      // metres per cell in x and y
  double vt_active_decay = 1.0;     // a template's decay growth per repeated view, and its floor
  double pc_vt_restore = 0.05;      // decay recovery per view

  template <class V>
  void visit(V& v) {
    v("pc_dim_xy", pc_dim_xy, "cells along x and along y");
    v("pc_dim_th", pc_dim_th, "cells along theta");
    v("pc_w_e_dim", pc_w_e_dim, "local excitation cube side, cells (odd)");
    v("pc_w_e_var", pc_w_e_var, "excitation Gaussian width, cells");
    v("pc_w_i_dim", pc_w_i_dim, "local inhibition cube side, cells (odd)");
    v("pc_w_i_var", pc_w_i_var, "inhibition Gaussian width, cells");
    v("pc_global_inhib", pc_global_inhib, "global inhibition per frame");
    v("pc_vt_inject_energy", pc_vt_inject_energy, "template injection energy");
    v("pc_cell_x_size", pc_cell_x_size, "metres per cell in x and y");
    v("vt_active_decay", vt_active_decay, "decay growth per repeated view and its floor");
    v("pc_vt_restore", pc_vt_restore, "decay recovery per view");
  }
  void check(const std::string& where) const;
};

/// The arithmetic kernel of local excitation and inhibition: AVX-512 where
/// the CPU has it, else portable code. Both give the same bits.
enum class PoseCellKernel { kAuto, kPortable };

/// The activity of the cells, dense in memory (theta-major, then y, then x,
/// as OpenRatSLAM lays it out) but visited only at the x, y and theta
/// coordinates that may hold activity. Each operation is one of OpenRatSLAM's
/// stages with its arithmetic in its order.
class PoseCellActivity {
 public:
  /// All cells zero. `options` must have passed check().
  explicit PoseCellActivity(const PoseCellOptions& options, PoseCellKernel kernel = PoseCellKernel::kAuto);

  int dimXy() const { return dim_xy_; }
  int dimTh() const { return dim_th_; }
  size_t index(int x, int y, int th) const { return (static_cast<size_t>(th) * dim_xy_ + y) * dim_xy_ + x; }
  double at(int x, int y, int th) const { return cells_[index(x, y, th)]; }
  /// Every cell, index(x, y, th) order.
  const std::vector<double>& cells() const { return cells_; }
  /// Adds energy to one cell (coordinates in range).
  void add(int x, int y, int th, double energy);
  /// Replaces every cell (size dimXy^2 * dimTh, index() order).
  void assign(const std::vector<double>& cells);

  /// Local excitation: every active cell spreads over the excitation cube.
  void excite();
  /// Local inhibition: subtracts the inhibition cube's spread of the activity.
  void inhibit();
  /// Subtracts pc_global_inhib from every cell, clipping at zero.
  void globalInhibit();
  /// Divides by the total and returns the total; a total that is not
  /// positive leaves the cells alone and returns it.
  double normalise();
  /// Path integration in x-y by `cells` (already divided by pc_cell_x_size;
  /// negative moves each layer backwards).
  void translate(double cells);
  /// Path integration along theta by `radians`.
  void rotate(double radians);
  /// OpenRatSLAM's find_best: the most active cell (the first in index
  /// order), refined by the circular mean over the 7x7x7 cells around it; x
  /// and y in [0, dimXy], theta in [0, dimTh]. Returns false, leaving `best`
  /// alone, when no cell is positive.
  bool findBest(Pose2& best) const;
  /// Activity summed over theta, scaled so that the maximum is 255.
  cv::Mat1b image() const;

  /// The sum of all cells (index order).
  double total() const;

 private:
  using Marks = std::vector<uint8_t>;
  static std::vector<int> list(const Marks& marks);
  static Marks dilate(const Marks& marks, int half);
  void scatter(const std::vector<double>& weights, int dim, const std::vector<int>& wrap_xy);

  int dim_xy_;
  int dim_th_;
  int e_dim_;
  int i_dim_;
  double global_inhib_;
  bool avx512_;
  std::vector<double> excite_weights_;  // (dz * dim + dy) * dim + dx
  std::vector<double> inhibit_weights_;
  std::vector<int> excite_wrap_xy_, inhibit_wrap_xy_;  // [o] = (o - half) mod dim_xy
  std::vector<double> xy_sin_, xy_cos_, th_sin_, th_cos_;  // find_best's population vector
  std::vector<double> cells_;
  std::vector<double> scratch_;  // all zero between operations
  // A superset of the coordinates of non-zero cells: a cell can be non-zero
  // only where its x, its y and its theta are all marked.
  Marks mark_x_, mark_y_, mark_th_;
};

/// RatSLAM's pose cells as a back end: the activity, plus one local view cell
/// per template remembering where it was learnt and its decay.
class PoseCellNetwork final : public Backend {
 public:
  explicit PoseCellNetwork(const PoseCellOptions& options, PoseCellKernel kernel = PoseCellKernel::kAuto);
  std::string name() const override { return "posecells"; }
  /// One frame (see the top of this file). Throws an input error, before
  /// changing anything, for non-finite odometry, a negative dt or a template
  /// id that is neither known nor the next new one; a config error when the
  /// activity dies out (a pc_global_inhib too large).
  void step(const FrameInput& in) override;
  /// The best cell: x, y in cells, theta in theta cells.
  Pose2 pose() const override { return best_; }
  /// OpenRatSLAM's get_delta_pc without the template angle: the Euclidean
  /// norm of the per-dimension wrap-around differences, in cells.
  double distance(const Pose2& a, const Pose2& b) const override;
  cv::Mat1b image() const override { return activity_.image(); }
  Json resolvedOptions() const override { return optionsToJson(options_); }

  const PoseCellActivity& activity() const { return activity_; }
  /// Templates seen so far.
  size_t numTemplates() const { return views_.size(); }
  /// A template's current decay (id < numTemplates()).
  double templateDecay(uint32_t id) const { return views_[id].decay; }

 private:
  struct ViewCell {
    double x, y, th;     // the best pose when the template was learnt
    double decay;        // >= vt_active_decay
    bool raised = false;  // decay above vt_active_decay (in raised_)
  };
  void odometry(double vtrans, double vrot, uint32_t frame);
  void view(uint32_t id);

  PoseCellOptions options_;
  PoseCellActivity activity_;
  Pose2 best_;
  std::vector<ViewCell> views_;
  std::vector<uint32_t> raised_;  // templates whose decay is above the floor
  uint32_t current_template_ = 0;  // OpenRatSLAM starts current_vt at 0
  bool first_frame_ = true;
};

}  // namespace ratvision::slam
