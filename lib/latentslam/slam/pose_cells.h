// RatSLAM's pose cells: a 3-D continuous attractor network over (x, y, heading), every axis
// wrapping around, with OpenRatSLAM's dynamics (Ball et al. 2013): local excitation and
// inhibition by separable Gaussian kernels, global inhibition, normalisation, path integration
// from odometry and energy injected by familiar view cells.
//
// Work is confined to the rows (heading, y) that hold activity, zero cells are skipped, and
// every buffer is allocated up front: a frame allocates nothing (except when a new view cell
// makes the table of view-cell positions grow).
#pragma once

#include <vector>

#include "latentslam/slam/motion.h"
#include "latentslam/slam/pose_cell_position.h"
#include "latentslam/util/config.h"

namespace lslam {

struct PoseCellOptions {
  int dim_xy = 21;
  int dim_th = 36;
  int excite_kernel = 7;
  double excite_var = 1.0;
  int inhibit_kernel = 5;
  double inhibit_var = 2.0;
  double global_inhibition = 0.00002;
  double view_injection = 0.15;
  double cell_size_m = 1.0;
  // A view cell active on consecutive frames injects less each time: its decay grows by
  // view_decay per repeat and recovers by view_restore per frame (OpenRatSLAM vt_active_decay,
  // pc_vt_restore). The newest view_recent cells inject nothing: they mark where we are anyway.
  double view_decay = 1.0;
  double view_restore = 0.05;
  int view_recent = 10;
};

template <class V>
void VisitFields(V& v, PoseCellOptions& o) {
  v("dim_xy", o.dim_xy, config::Between(3, 256));
  v("dim_th", o.dim_th, config::Between(3, 360));
  v("excite_kernel", o.excite_kernel, config::Between(1, 63));
  v("excite_var", o.excite_var, config::Between(0, 1000));
  v("inhibit_kernel", o.inhibit_kernel, config::Between(1, 63));
  v("inhibit_var", o.inhibit_var, config::Between(0, 1000));
  v("global_inhibition", o.global_inhibition, config::Between(0, 1));
  v("view_injection", o.view_injection, config::Between(0, 1000));
  v("cell_size_m", o.cell_size_m, config::Between(1e-3, 100));
  v("view_decay", o.view_decay, config::Between(0, 1000));
  v("view_restore", o.view_restore, config::Between(0, 1000));
  v("view_recent", o.view_recent, config::Between(0, 1000000));
}

class PoseCells {
 public:
  // Starts with all activity in the centre cell (dim/2 on each axis).
  explicit PoseCells(const PoseCellOptions& options);

  // One frame, in OpenRatSLAM's order: the frame's view cell injects energy at the place it was
  // first seen (a new cell instead remembers the current peak), then the attractor dynamics,
  // then path integration by `motion`, then the peak readout, which is returned.
  // view_cell: ids are dense from 0, a new cell is the next id (== view_cells()); -1 = none.
  const PoseCellPosition& Step(int view_cell, const Motion& motion);

  // The parts of Step.
  void Inject(int x, int y, int th, double energy);  // indices are wrapped into the grid
  void Attract();                                    // excite, inhibit, global inhibit, normalise
  void PathIntegrate(const Motion& motion);          // translation in m, rotation in rad
  const PoseCellPosition& UpdatePeak();

  const PoseCellPosition& peak() const { return peak_; }
  double peak_heading_rad() const;

  // Activity, laid out as index (th * dim_xy + y) * dim_xy + x.
  const std::vector<double>& activity() const { return cells_; }
  double at(int x, int y, int th) const { return cells_[Index(x, y, th)]; }
  PoseCellGrid grid() const { return {n_xy_, n_th_}; }
  int dim_xy() const { return n_xy_; }
  int dim_th() const { return n_th_; }

  // View cells seen so far and where in the grid each was first seen.
  int view_cells() const { return static_cast<int>(views_.size()); }
  const PoseCellPosition& view_cell_position(int id) const { return views_[id].at; }
  // Adds the next view cell as seen before (--load-map): where it belongs in the grid.
  void RestoreViewCell(const PoseCellPosition& at) { views_.push_back({at, options_.view_decay, frame_}); }

 private:
  struct ViewCell {
    PoseCellPosition at;
    double decay = 0;  // after the restore of frame `frame`
    long long frame = 0;
  };
  struct Kernel {
    std::vector<double> w;              // 1-D weights, sum 1
    std::vector<int> xy_wrap, th_wrap;  // source index + tap -> destination index
    int half = 0;
  };

  size_t Index(int x, int y, int th) const { return (static_cast<size_t>(th) * n_xy_ + y) * n_xy_ + x; }
  double* Row(std::vector<double>& v, int th, int y) { return v.data() + Index(0, y, th); }
  static Kernel MakeKernel(int size, double sigma, int n_xy, int n_th);
  void ObserveView(int view_cell);
  // dst = k * cells_ over the active box; marks the dilated box in box_th_/box_y_ scratch lists.
  void Convolve(const Kernel& k, std::vector<double>& dst);
  void Dilate(const std::vector<char>& in, int half, std::vector<char>& out) const;
  void ShrinkBox();  // recomputes the active rows exactly
  void ListBox();    // refreshes th_list_ / y_list_ from the masks

  PoseCellOptions options_;
  int n_xy_ = 0;
  int n_th_ = 0;
  Kernel excite_, inhibit_;
  std::vector<double> cells_, a_, b_, c_, plane_;
  // Rows outside (th in th_on_) x (y in y_on_) hold no activity.
  std::vector<char> th_on_, y_on_, th_dil_, y_dil_, th_tmp_, y_tmp_;
  std::vector<int> th_list_, y_list_, th_dil_list_, y_dil_list_;
  std::vector<double> sum_x_, sum_y_, sum_th_;
  std::vector<double> cos_xy_, sin_xy_, cos_th_, sin_th_;
  PoseCellPosition peak_;
  std::vector<ViewCell> views_;
  int last_view_ = -1;
  long long frame_ = 0;
};

}  // namespace lslam
