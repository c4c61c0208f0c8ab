#include "latentslam/slam/pose_cells.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lslam {
namespace {

// OpenRatSLAM reads the peak from the best cell and this many cells either side of it.
constexpr int kPeakCells = 3;

int Mod(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// Circular mean of positions on a ring of n cells, from the summed sin/cos; in [0, n).
double RingMean(double sin_sum, double cos_sum, int n) {
  double v = std::atan2(sin_sum, cos_sum) * n / (2 * kPi);
  if (v < 0) v += n;
  if (v >= n) v -= n;
  return v;
}

// dst[0..n) += w * src[0..n)
void Axpy(double* dst, const double* src, double w, int n) {
  for (int i = 0; i < n; ++i) dst[i] += w * src[i];
}

void List(const std::vector<char>& mask, std::vector<int>& out) {
  out.clear();
  for (int i = 0; i < static_cast<int>(mask.size()); ++i) {
    if (mask[i]) out.push_back(i);
  }
}

}  // namespace

PoseCells::Kernel PoseCells::MakeKernel(int size, double sigma, int n_xy, int n_th) {
  Kernel k;
  k.half = size / 2;
  k.w.resize(size);
  double total = 0;
  for (int j = 0; j < size; ++j) {
    const double d = j - k.half;
    // A zero variance is a kernel that keeps activity where it is.
    k.w[j] = sigma > 0 ? std::exp(-d * d / (2 * sigma * sigma)) : (j == k.half ? 1.0 : 0.0);
    total += k.w[j];
  }
  for (double& w : k.w) w /= total;
  // Source index i plus tap j lands on (i + j - half) wrapped.
  for (int i = 0; i < n_xy + size - 1; ++i) k.xy_wrap.push_back(Mod(i - k.half, n_xy));
  for (int i = 0; i < n_th + size - 1; ++i) k.th_wrap.push_back(Mod(i - k.half, n_th));
  return k;
}

PoseCells::PoseCells(const PoseCellOptions& options) : options_(options), n_xy_(options.dim_xy), n_th_(options.dim_th) {
  if (n_xy_ < 1 || n_th_ < 1 || options.excite_kernel < 1 || options.inhibit_kernel < 1) {
    throw std::invalid_argument("PoseCells: dimensions and kernel sizes must be positive");
  }
  excite_ = MakeKernel(options.excite_kernel, options.excite_var, n_xy_, n_th_);
  inhibit_ = MakeKernel(options.inhibit_kernel, options.inhibit_var, n_xy_, n_th_);
  const size_t size = static_cast<size_t>(n_xy_) * n_xy_ * n_th_;
  cells_.assign(size, 0.0);
  a_.assign(size, 0.0);
  b_.assign(size, 0.0);
  c_.assign(size, 0.0);
  plane_.assign(static_cast<size_t>(n_xy_) * n_xy_, 0.0);
  th_on_.assign(n_th_, 0);
  th_dil_.assign(n_th_, 0);
  th_tmp_.assign(n_th_, 0);
  y_on_.assign(n_xy_, 0);
  y_dil_.assign(n_xy_, 0);
  y_tmp_.assign(n_xy_, 0);
  for (auto* l : {&th_list_, &th_dil_list_}) l->reserve(n_th_);
  for (auto* l : {&y_list_, &y_dil_list_}) l->reserve(n_xy_);
  for (int i = 0; i < n_xy_; ++i) {
    cos_xy_.push_back(std::cos(2 * kPi * i / n_xy_));
    sin_xy_.push_back(std::sin(2 * kPi * i / n_xy_));
  }
  for (int i = 0; i < n_th_; ++i) {
    cos_th_.push_back(std::cos(2 * kPi * i / n_th_));
    sin_th_.push_back(std::sin(2 * kPi * i / n_th_));
  }
  const int cx = n_xy_ / 2, ct = n_th_ / 2;
  cells_[Index(cx, cx, ct)] = 1.0;
  th_on_[ct] = 1;
  y_on_[cx] = 1;
  ListBox();
  peak_ = {static_cast<double>(cx), static_cast<double>(cx), static_cast<double>(ct)};
}

double PoseCells::peak_heading_rad() const { return WrapAngle(peak_.th * 2 * kPi / n_th_); }

const PoseCellPosition& PoseCells::Step(int view_cell, const Motion& motion) {
  ObserveView(view_cell);
  Attract();
  PathIntegrate(motion);
  UpdatePeak();
  ++frame_;
  return peak_;
}

void PoseCells::ObserveView(int view_cell) {
  const int known = view_cells();
  if (view_cell > known) {
    throw std::out_of_range("PoseCells: view cell " + std::to_string(view_cell) + " skips ids (next new id is " +
                            std::to_string(known) + ")");
  }
  const double min_decay = options_.view_decay;
  if (view_cell == known) {
    views_.push_back({peak_, min_decay, frame_});
  } else if (view_cell >= 0) {
    ViewCell& v = views_[view_cell];
    // Decay as it stood before this frame's restore (restores are applied lazily).
    const double idle = static_cast<double>(frame_ - 1 - v.frame);
    double decay = std::max(min_decay, v.decay - options_.view_restore * idle);
    if (view_cell + options_.view_recent < known) {
      if (view_cell == last_view_) decay += options_.view_decay;
      const double energy = options_.view_injection * (30.0 - std::exp(1.2 * decay)) / 30.0;
      if (energy > 0) {
        Inject(static_cast<int>(v.at.x), static_cast<int>(v.at.y), static_cast<int>(v.at.th), energy);
      }
    }
    v.decay = std::max(min_decay, decay - options_.view_restore);
    v.frame = frame_;
  }
  last_view_ = view_cell;
}

void PoseCells::Inject(int x, int y, int th, double energy) {
  x = Mod(x, n_xy_);
  y = Mod(y, n_xy_);
  th = Mod(th, n_th_);
  cells_[Index(x, y, th)] += energy;
  if (!th_on_[th] || !y_on_[y]) {
    th_on_[th] = 1;
    y_on_[y] = 1;
    ListBox();
  }
}

void PoseCells::ListBox() {
  List(th_on_, th_list_);
  List(y_on_, y_list_);
}

void PoseCells::Dilate(const std::vector<char>& in, int half, std::vector<char>& out) const {
  const int n = static_cast<int>(in.size());
  std::fill(out.begin(), out.end(), 0);
  for (int i = 0; i < n; ++i) {
    if (!in[i]) continue;
    if (2 * half + 1 >= n) {
      std::fill(out.begin(), out.end(), 1);
      return;
    }
    for (int d = -half; d <= half; ++d) out[Mod(i + d, n)] = 1;
  }
}

void PoseCells::Convolve(const Kernel& k, std::vector<double>& dst) {
  const int n = n_xy_;
  const int taps = static_cast<int>(k.w.size());
  Dilate(th_on_, k.half, th_dil_);
  Dilate(y_on_, k.half, y_dil_);
  List(th_dil_, th_dil_list_);
  List(y_dil_, y_dil_list_);
  // Along x, cell by cell, skipping empty cells: cells_ -> a_.
  for (int t : th_list_) {
    for (int y : y_list_) {
      const double* s = Row(cells_, t, y);
      double* d = Row(a_, t, y);
      std::fill(d, d + n, 0.0);
      for (int x = 0; x < n; ++x) {
        const double v = s[x];
        if (v == 0) continue;
        for (int j = 0; j < taps; ++j) d[k.xy_wrap[x + j]] += v * k.w[j];
      }
    }
  }
  // Along y, row by row: a_ -> b_.
  for (int t : th_list_) {
    for (int y : y_dil_list_) std::fill(Row(b_, t, y), Row(b_, t, y) + n, 0.0);
    for (int y : y_list_) {
      const double* s = Row(a_, t, y);
      for (int j = 0; j < taps; ++j) Axpy(Row(b_, t, k.xy_wrap[y + j]), s, k.w[j], n);
    }
  }
  // Along heading, row by row: b_ -> dst.
  for (int t : th_dil_list_) {
    for (int y : y_dil_list_) std::fill(Row(dst, t, y), Row(dst, t, y) + n, 0.0);
  }
  for (int t : th_list_) {
    for (int j = 0; j < taps; ++j) {
      const int to = k.th_wrap[t + j];
      for (int y : y_dil_list_) Axpy(Row(dst, to, y), Row(b_, t, y), k.w[j], n);
    }
  }
}

void PoseCells::ShrinkBox() {
  std::fill(th_tmp_.begin(), th_tmp_.end(), 0);
  std::fill(y_tmp_.begin(), y_tmp_.end(), 0);
  for (int t : th_list_) {
    for (int y : y_list_) {
      const double* r = Row(cells_, t, y);
      if (std::any_of(r, r + n_xy_, [](double v) { return v != 0; })) th_tmp_[t] = y_tmp_[y] = 1;
    }
  }
  th_on_.swap(th_tmp_);
  y_on_.swap(y_tmp_);
  ListBox();
}

void PoseCells::Attract() {
  const int n = n_xy_;
  // Local excitation, in place (cells_ is read fully before it is written).
  Convolve(excite_, cells_);
  th_on_.swap(th_dil_);
  y_on_.swap(y_dil_);
  ListBox();
  // Local inhibition: cells_ -= inhibit * cells_.
  Convolve(inhibit_, c_);
  for (int t : th_dil_list_) {
    for (int y : y_dil_list_) Axpy(Row(cells_, t, y), Row(c_, t, y), -1.0, n);
  }
  th_on_.swap(th_dil_);
  y_on_.swap(y_dil_);
  ListBox();
  // Global inhibition, then normalisation to a total of 1.
  const double g = options_.global_inhibition;
  double total = 0;
  for (int t : th_list_) {
    for (int y : y_list_) {
      double* r = Row(cells_, t, y);
      for (int x = 0; x < n; ++x) {
        r[x] = r[x] >= g ? r[x] - g : 0.0;
        total += r[x];
      }
    }
  }
  ShrinkBox();
  if (total <= 0) {
    // Everything was inhibited away (only possible with extreme options): restart at the peak.
    Inject(static_cast<int>(peak_.x), static_cast<int>(peak_.y), static_cast<int>(peak_.th), 1.0);
    return;
  }
  for (int t : th_list_) {
    for (int y : y_list_) {
      double* r = Row(cells_, t, y);
      for (int x = 0; x < n; ++x) r[x] /= total;
    }
  }
}

void PoseCells::PathIntegrate(const Motion& motion) {
  const int n = n_xy_;
  const double f = motion.forward_m / options_.cell_size_m;
  const double l = motion.left_m / options_.cell_size_m;
  if (f != 0 || l != 0) {
    // Each heading plane moves along its own heading, by bilinear interpolation.
    std::fill(y_tmp_.begin(), y_tmp_.end(), 0);
    for (int t : th_list_) {
      const double dx = f * cos_th_[t] - l * sin_th_[t];
      const double dy = f * sin_th_[t] + l * cos_th_[t];
      const double ix = std::floor(dx), iy = std::floor(dy);
      const double fx = dx - ix, fy = dy - iy;
      const int sx = Mod(static_cast<int>(ix), n), sy = Mod(static_cast<int>(iy), n);
      const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
      std::fill(plane_.begin(), plane_.end(), 0.0);
      for (int y : y_list_) {
        const double* s = Row(cells_, t, y);
        const int y0 = y + sy >= n ? y + sy - n : y + sy;
        const int y1 = y0 + 1 == n ? 0 : y0 + 1;
        y_tmp_[y0] = y_tmp_[y1] = 1;
        double* d0 = plane_.data() + static_cast<size_t>(y0) * n;
        double* d1 = plane_.data() + static_cast<size_t>(y1) * n;
        for (int x = 0; x < n; ++x) {
          const double v = s[x];
          if (v == 0) continue;
          const int x0 = x + sx >= n ? x + sx - n : x + sx;
          const int x1 = x0 + 1 == n ? 0 : x0 + 1;
          d0[x0] += v * w00;
          d0[x1] += v * w10;
          d1[x0] += v * w01;
          d1[x1] += v * w11;
        }
      }
      std::copy(plane_.begin(), plane_.end(), Row(cells_, t, 0));
    }
    y_on_.swap(y_tmp_);
    ListBox();
  }
  if (motion.yaw_rad != 0) {
    // Whole planes shift in heading: by floor and ceil of the shift, weighted by its fraction.
    const double r = std::fabs(motion.yaw_rad) / (2 * kPi / n_th_);
    const double whole = std::floor(r);
    double w = r - whole;
    const int sign = motion.yaw_rad < 0 ? -1 : 1;
    const int s1 = sign * static_cast<int>(whole);
    const int s2 = w == 0 ? s1 : s1 + sign;
    if (w == 0) w = 1;
    std::fill(th_tmp_.begin(), th_tmp_.end(), 0);
    for (int t : th_list_) th_tmp_[Mod(t + s1, n_th_)] = th_tmp_[Mod(t + s2, n_th_)] = 1;
    List(th_tmp_, th_dil_list_);
    for (int t : th_dil_list_) {
      for (int y : y_list_) std::fill(Row(a_, t, y), Row(a_, t, y) + n, 0.0);
    }
    for (int t : th_list_) {
      for (int y : y_list_) {
        Axpy(Row(a_, Mod(t + s1, n_th_), y), Row(cells_, t, y), 1 - w, n);
        Axpy(Row(a_, Mod(t + s2, n_th_), y), Row(cells_, t, y), w, n);
      }
    }
    for (int t : th_list_) {
      for (int y : y_list_) std::fill(Row(cells_, t, y), Row(cells_, t, y) + n, 0.0);
    }
    for (int t : th_dil_list_) {
      for (int y : y_list_) std::copy(Row(a_, t, y), Row(a_, t, y) + n, Row(cells_, t, y));
    }
    th_on_.swap(th_tmp_);
    ListBox();
  }
}

const PoseCellPosition& PoseCells::UpdatePeak() {
  // The best cell, first in memory order on ties.
  double best = -1;
  int bx = 0, by = 0, bt = 0;
  for (int t : th_list_) {
    for (int y : y_list_) {
      const double* r = Row(cells_, t, y);
      for (int x = 0; x < n_xy_; ++x) {
        if (r[x] > best) {
          best = r[x];
          bx = x;
          by = y;
          bt = t;
        }
      }
    }
  }
  // Population-vector average of the cells around it, per axis, on each axis's ring.
  const int rxy = std::min(kPeakCells, (n_xy_ - 1) / 2);
  const int rth = std::min(kPeakCells, (n_th_ - 1) / 2);
  double xs = 0, xc = 0, ys = 0, yc = 0, ts = 0, tc = 0;
  for (int dt = -rth; dt <= rth; ++dt) {
    const int t = Mod(bt + dt, n_th_);
    for (int dy = -rxy; dy <= rxy; ++dy) {
      const int y = Mod(by + dy, n_xy_);
      const double* r = Row(cells_, t, y);
      for (int dx = -rxy; dx <= rxy; ++dx) {
        const int x = Mod(bx + dx, n_xy_);
        const double v = r[x];
        xs += v * sin_xy_[x];
        xc += v * cos_xy_[x];
        ys += v * sin_xy_[y];
        yc += v * cos_xy_[y];
        ts += v * sin_th_[t];
        tc += v * cos_th_[t];
      }
    }
  }
  peak_ = {RingMean(xs, xc, n_xy_), RingMean(ys, yc, n_xy_), RingMean(ts, tc, n_th_)};
  return peak_;
}

}  // namespace lslam
