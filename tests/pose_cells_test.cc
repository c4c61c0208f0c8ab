#include "latentslam/slam/pose_cells.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace lslam {
namespace {

int Wrap(int i, int n) { return ((i % n) + n) % n; }

// A plain, dense pose-cell network written straight from the OpenRatSLAM description: full 3-D
// kernels applied at every cell, bilinear path integration by gathering from the source
// position, and the peak decoded OpenRatSLAM's way. Slow and obvious, to check PoseCells.
class DensePoseCells {
 public:
  explicit DensePoseCells(const PoseCellOptions& o)
      : o_(o), n_(o.dim_xy), nt_(o.dim_th), p_(static_cast<size_t>(n_) * n_ * nt_, 0.0) {
    excite_ = Kernel3(o.excite_kernel, o.excite_var);
    inhibit_ = Kernel3(o.inhibit_kernel, o.inhibit_var);
    at(n_ / 2, n_ / 2, nt_ / 2) = 1.0;
  }

  double& at(int x, int y, int t) { return p_[(static_cast<size_t>(t) * n_ + y) * n_ + x]; }
  const std::vector<double>& cells() const { return p_; }

  void Inject(int x, int y, int t, double e) { at(Wrap(x, n_), Wrap(y, n_), Wrap(t, nt_)) += e; }

  void Attract() {
    p_ = Spread(excite_, o_.excite_kernel);
    const std::vector<double> inhibition = Spread(inhibit_, o_.inhibit_kernel);
    for (size_t i = 0; i < p_.size(); ++i) p_[i] -= inhibition[i];
    for (double& v : p_) v = v >= o_.global_inhibition ? v - o_.global_inhibition : 0.0;
    const double total = std::accumulate(p_.begin(), p_.end(), 0.0);
    for (double& v : p_) v /= total;
  }

  void PathIntegrate(const Motion& m) {
    const double f = m.forward_m / o_.cell_size_m, l = m.left_m / o_.cell_size_m;
    std::vector<double> out(p_.size(), 0.0);
    for (int t = 0; t < nt_; ++t) {
      const double th = 2 * kPi * t / nt_;
      const double dx = f * std::cos(th) - l * std::sin(th);
      const double dy = f * std::sin(th) + l * std::cos(th);
      for (int y = 0; y < n_; ++y) {
        for (int x = 0; x < n_; ++x) {
          // Where this cell's new value comes from, interpolated bilinearly.
          const double sx = x - dx, sy = y - dy;
          const int x0 = static_cast<int>(std::floor(sx)), y0 = static_cast<int>(std::floor(sy));
          const double ax = sx - x0, ay = sy - y0;
          out[(static_cast<size_t>(t) * n_ + y) * n_ + x] = (1 - ax) * (1 - ay) * at(Wrap(x0, n_), Wrap(y0, n_), t) +
                                                            ax * (1 - ay) * at(Wrap(x0 + 1, n_), Wrap(y0, n_), t) +
                                                            (1 - ax) * ay * at(Wrap(x0, n_), Wrap(y0 + 1, n_), t) +
                                                            ax * ay * at(Wrap(x0 + 1, n_), Wrap(y0 + 1, n_), t);
        }
      }
    }
    p_ = out;
    if (m.yaw_rad == 0) return;
    const double size = 2 * kPi / nt_;
    const double r = std::fabs(m.yaw_rad) / size;
    double w = r - std::floor(r);
    const int sign = m.yaw_rad < 0 ? -1 : 1;
    const int s1 = sign * static_cast<int>(std::floor(r)), s2 = sign * static_cast<int>(std::ceil(r));
    if (w == 0) w = 1;
    std::vector<double> rot(p_.size());
    for (int t = 0; t < nt_; ++t) {
      for (int y = 0; y < n_; ++y) {
        for (int x = 0; x < n_; ++x) {
          rot[(static_cast<size_t>(t) * n_ + y) * n_ + x] =
              (1 - w) * at(x, y, Wrap(t - s1, nt_)) + w * at(x, y, Wrap(t - s2, nt_));
        }
      }
    }
    p_ = rot;
  }

  // OpenRatSLAM's find_best: the max cell, sums over +-3 cells, population vector per axis
  // with its (i + 1) lookup tables.
  PoseCellPosition Peak() {
    double best = 0;
    int bx = 0, by = 0, bt = 0;
    for (int t = 0; t < nt_; ++t)
      for (int y = 0; y < n_; ++y)
        for (int x = 0; x < n_; ++x)
          if (at(x, y, t) > best) best = at(x, y, t), bx = x, by = y, bt = t;
    std::vector<double> xs(n_, 0.0), ys(n_, 0.0), ts(nt_, 0.0);
    for (int t = bt - 3; t <= bt + 3; ++t)
      for (int y = by - 3; y <= by + 3; ++y)
        for (int x = bx - 3; x <= bx + 3; ++x) {
          const double v = at(Wrap(x, n_), Wrap(y, n_), Wrap(t, nt_));
          xs[Wrap(x, n_)] += v;
          ys[Wrap(y, n_)] += v;
          ts[Wrap(t, nt_)] += v;
        }
    auto decode = [](const std::vector<double>& sums) {
      const int n = static_cast<int>(sums.size());
      double s = 0, c = 0;
      for (int i = 0; i < n; ++i) {
        s += std::sin((i + 1) * 2 * kPi / n) * sums[i];
        c += std::cos((i + 1) * 2 * kPi / n) * sums[i];
      }
      double v = std::atan2(s, c) * n / (2 * kPi) - 1.0;
      while (v < 0) v += n;
      while (v >= n) v -= n;
      return v;
    };
    return {decode(xs), decode(ys), decode(ts)};
  }

 private:
  // OpenRatSLAM's 3-D kernel: a product Gaussian over the cube, normalised to sum 1.
  static std::vector<double> Kernel3(int dim, double var) {
    std::vector<double> w;
    const int c = dim / 2;
    for (int k = 0; k < dim; ++k)
      for (int j = 0; j < dim; ++j)
        for (int i = 0; i < dim; ++i)
          w.push_back(std::exp(-((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c)) / (2 * var * var)));
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    for (double& v : w) v /= total;
    return w;
  }

  std::vector<double> Spread(const std::vector<double>& w, int dim) {
    std::vector<double> out(p_.size(), 0.0);
    const int c = dim / 2;
    for (int t = 0; t < nt_; ++t)
      for (int y = 0; y < n_; ++y)
        for (int x = 0; x < n_; ++x) {
          const double v = at(x, y, t);
          size_t next = 0;
          for (int k = 0; k < dim; ++k)
            for (int j = 0; j < dim; ++j)
              for (int i = 0; i < dim; ++i) {
                const int xo = Wrap(x + i - c, n_), yo = Wrap(y + j - c, n_), to = Wrap(t + k - c, nt_);
                out[(static_cast<size_t>(to) * n_ + yo) * n_ + xo] += v * w[next++];
              }
        }
    return out;
  }

  PoseCellOptions o_;
  int n_, nt_;
  std::vector<double> p_;
  std::vector<double> excite_, inhibit_;
};

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

double Total(const PoseCells& pc) { return std::accumulate(pc.activity().begin(), pc.activity().end(), 0.0); }

// Signed wrapped difference b - a on a ring of n.
double RingDelta(double a, double b, int n) {
  double d = std::fmod(b - a, static_cast<double>(n));
  if (d > n / 2.0) d -= n;
  if (d < -n / 2.0) d += n;
  return d;
}

TEST(PoseCellsTest, StartsWithOneCellAtTheCentre) {
  PoseCells pc(PoseCellOptions{});
  EXPECT_EQ(pc.at(10, 10, 18), 1.0);
  EXPECT_DOUBLE_EQ(Total(pc), 1.0);
  EXPECT_DOUBLE_EQ(pc.peak().x, 10);
  EXPECT_DOUBLE_EQ(pc.peak().y, 10);
  EXPECT_DOUBLE_EQ(pc.peak().th, 18);
}

// The sparse, separable network against the dense reference: injections (also across the grid
// edges), sub-cell and multi-cell translations forward and sideways, turns both ways.
TEST(PoseCellsTest, MatchesDenseReference) {
  PoseCellOptions o;
  o.cell_size_m = 0.5;
  PoseCells fast(o);
  DensePoseCells dense(o);
  const std::vector<Motion> motions = {
      {0.2, 0.0, 0.05},  {0.35, 0.1, -0.2}, {0.0, 0.0, 0.0},          {0.7, -0.3, 0.4},  {-0.4, 0.0, 0.0},
      {0.1, 0.25, -1.0}, {1.3, 0.0, 0.175}, {0.2, 0.0, 2 * kPi / 36}, {0.0, -0.6, -3.5}, {0.45, 0.05, 0.01}};
  const int injections[][4] = {{2, 3, 30, 0}, {20, 0, 1, 0}, {5, 5, 5, 0}};
  for (int step = 0; step < 30; ++step) {
    if (step % 7 == 3) {
      const auto& in = injections[(step / 7) % 3];
      fast.Inject(in[0], in[1], in[2], 0.12);
      dense.Inject(in[0], in[1], in[2], 0.12);
    }
    fast.Attract();
    dense.Attract();
    ASSERT_LT(MaxAbsDiff(fast.activity(), dense.cells()), 1e-9) << "after attract, step " << step;
    const Motion& m = motions[step % motions.size()];
    fast.PathIntegrate(m);
    dense.PathIntegrate(m);
    ASSERT_LT(MaxAbsDiff(fast.activity(), dense.cells()), 1e-9) << "after motion, step " << step;
    const PoseCellPosition a = fast.UpdatePeak(), b = dense.Peak();
    EXPECT_NEAR(RingDelta(a.x, b.x, 21), 0, 1e-9) << step;
    EXPECT_NEAR(RingDelta(a.y, b.y, 21), 0, 1e-9) << step;
    EXPECT_NEAR(RingDelta(a.th, b.th, 36), 0, 1e-9) << step;
  }
  EXPECT_NEAR(Total(fast), 1.0, 1e-9);
}

TEST(PoseCellsTest, MatchesDenseReferenceOnASmallOddGrid) {
  PoseCellOptions o;
  o.dim_xy = 7;  // the excitation kernel covers the whole ring
  o.dim_th = 5;
  o.excite_var = 1.5;
  PoseCells fast(o);
  DensePoseCells dense(o);
  for (int step = 0; step < 12; ++step) {
    if (step % 4 == 1) {
      fast.Inject(step, 2 * step, -step, 0.2);
      dense.Inject(step, 2 * step, -step, 0.2);
    }
    fast.Attract();
    dense.Attract();
    const Motion m{0.3 * step - 1.0, 0.2, 0.4 * (step % 3 - 1)};
    fast.PathIntegrate(m);
    dense.PathIntegrate(m);
    ASSERT_LT(MaxAbsDiff(fast.activity(), dense.cells()), 1e-9) << step;
  }
}

// A packet keeps its shape under the dynamics and path integration moves its peak by
// translation / cell size along its heading. The attractor holds the packet back a little
// between cells (measured: 7.92 of 8 cells, 9.09 of 9 heading cells; the dense reference
// agrees), so the tolerances are a fraction of a cell.
TEST(PoseCellsTest, PathIntegrationMovesThePeakByTheExpectedCells) {
  PoseCellOptions o;
  o.cell_size_m = 0.5;
  PoseCells pc(o);
  for (int i = 0; i < 5; ++i) pc.Step(-1, {});  // settle into a packet
  const PoseCellPosition start = pc.peak();
  EXPECT_NEAR(start.x, 10, 1e-9);
  // Heading cell 18 is pi: forward motion runs along -x. 4 m = 8 cells.
  for (int i = 0; i < 16; ++i) pc.Step(-1, {0.25, 0, 0});
  EXPECT_NEAR(RingDelta(start.x, pc.peak().x, 21), -8.0, 0.15);
  EXPECT_NEAR(RingDelta(start.y, pc.peak().y, 21), 0.0, 1e-6);
  // Sideways (left of heading pi is -y): 2 m = 4 cells.
  const PoseCellPosition mid = pc.peak();
  for (int i = 0; i < 8; ++i) pc.Step(-1, {0, 0.25, 0});
  EXPECT_NEAR(RingDelta(mid.y, pc.peak().y, 21), -4.0, 0.15);
  EXPECT_NEAR(RingDelta(mid.x, pc.peak().x, 21), 0.0, 0.05);
  // Turning by 90 degrees = 9 heading cells.
  for (int i = 0; i < 10; ++i) pc.Step(-1, {0, 0, kPi / 20});
  EXPECT_NEAR(RingDelta(start.th, pc.peak().th, 36), 9.0, 0.15);
  EXPECT_NEAR(pc.peak_heading_rad(), -kPi / 2, 0.15 * 2 * kPi / 36);
  EXPECT_NEAR(Total(pc), 1.0, 1e-9);
}

TEST(PoseCellsTest, PacketWrapsAroundTheGridEdge) {
  PoseCells pc(PoseCellOptions{});
  for (int i = 0; i < 5; ++i) pc.Step(-1, {});
  const double peak_value = *std::max_element(pc.activity().begin(), pc.activity().end());
  // Run 30 m along -x on a 21-cell ring: past the edge at x = 0 and on from x = 20.
  double prev = pc.peak().x;
  bool crossed = false;
  for (int i = 0; i < 60; ++i) {
    pc.Step(-1, {0.5, 0, 0});
    if (pc.peak().x > prev + 10) crossed = true;  // jumped from near 0 to near 21
    prev = pc.peak().x;
  }
  EXPECT_TRUE(crossed);
  EXPECT_NEAR(pc.peak().x, 10.0 - 30.0 + 21.0, 0.4);  // measured 1.30: 1% lag, see above
  EXPECT_NEAR(pc.peak().y, 10.0, 1e-6);
  // The packet came through whole: same height, activity on both sides of the edge sums to 1.
  EXPECT_NEAR(*std::max_element(pc.activity().begin(), pc.activity().end()), peak_value, 0.02);
  EXPECT_NEAR(Total(pc), 1.0, 1e-9);
  // Now across the heading seam and the y edge.
  for (int i = 0; i < 20; ++i) pc.Step(-1, {0, 0, 0.35});  // 7 rad: once round and then some
  EXPECT_NEAR(RingDelta(18.0, pc.peak().th, 36), 7.0 / (2 * kPi / 36) - 36, 0.1);
}

TEST(PoseCellsTest, InjectionMovesThePeak) {
  PoseCells pc(PoseCellOptions{});
  for (int i = 0; i < 5; ++i) pc.Step(-1, {});
  for (int i = 0; i < 10; ++i) {
    pc.Inject(3, 15, 5, 0.15);
    pc.Attract();
  }
  pc.UpdatePeak();
  EXPECT_NEAR(pc.peak().x, 3, 0.1);
  EXPECT_NEAR(pc.peak().y, 15, 0.1);
  EXPECT_NEAR(pc.peak().th, 5, 0.1);
}

// A view cell seen again far from where it was learnt pulls the peak back there; cells seen in
// the last view_recent frames' worth of new cells do not.
TEST(PoseCellsTest, FamiliarViewCellsInjectWhereTheyWereLearnt) {
  PoseCellOptions o;
  PoseCells pc(o);
  for (int i = 0; i < 5; ++i) pc.Step(-1, {});
  pc.Step(0, {});  // cell 0 learnt at the centre
  pc.Step(1, {});  // cell 1 too
  EXPECT_NEAR(pc.view_cell_position(0).x, 10, 1e-9);
  // Fly 6 m away, learning 12 more cells on the way.
  for (int i = 2; i < 14; ++i) pc.Step(i, {0.5, 0, 0});
  EXPECT_NEAR(RingDelta(10, pc.peak().x, 21), -6, 0.1);
  EXPECT_EQ(pc.view_cells(), 14);
  // A recent cell (12) injects nothing: the packet stays.
  PoseCells copy = pc;
  for (int i = 0; i < 20; ++i) copy.Step(12, {});
  EXPECT_NEAR(RingDelta(10, copy.peak().x, 21), -6, 0.1);
  // Alternating two old cells (no decay build-up) brings the peak back to the centre.
  int frames = 0;
  while (std::fabs(RingDelta(10, pc.peak().x, 21)) > 0.5 && frames < 100) {
    pc.Step(frames % 2, {});
    ++frames;
  }
  EXPECT_LT(frames, 100);
  EXPECT_NEAR(pc.peak().x, 10, 0.5);
  EXPECT_NEAR(pc.peak().th, 18, 0.5);
}

// One old view cell held on consecutive frames injects on its first two frames only
// (OpenRatSLAM's decay: 0.15 * (30 - e^(1.2 decay)) / 30 drops below zero at decay 3).
TEST(PoseCellsTest, AViewHeldStillStopsInjecting) {
  PoseCellOptions o;
  o.view_recent = 0;
  o.global_inhibition = 0;
  PoseCells pc(o);
  pc.Step(0, {});
  for (int i = 0; i < 3; ++i) pc.Step(-1, {});
  std::vector<double> gained;
  for (int i = 0; i < 4; ++i) {
    PoseCells with = pc, without = pc;
    // Before normalisation the injected energy shows as the total's excess over 1.
    with.Step(0, {});
    without.Step(-1, {});
    gained.push_back(MaxAbsDiff(with.activity(), without.activity()));
    pc = with;
  }
  EXPECT_GT(gained[0], 1e-3);
  EXPECT_GT(gained[1], 1e-3);
  EXPECT_LT(gained[2], 1e-12);
  EXPECT_LT(gained[3], 1e-12);
}

TEST(PoseCellsTest, SkippingViewCellIdsIsAnError) {
  PoseCells pc(PoseCellOptions{});
  pc.Step(0, {});
  EXPECT_THROW(pc.Step(2, {}), std::out_of_range);
}

TEST(PoseCellsTest, DistanceWrapsOnEveryAxis) {
  EXPECT_NEAR(PoseCellDistance({0.5, 20.5, 35}, {20.5, 0.5, 1}, 21, 36), std::sqrt(1 + 1 + 4), 1e-12);
  EXPECT_NEAR(PoseCellDistance({3, 4, 0}, {6, 8, 0}, 21, 36), 5, 1e-12);
}

}  // namespace
}  // namespace lslam
