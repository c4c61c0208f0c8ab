#include "latentslam/slam/pose_cell_position.h"

#include <algorithm>
#include <cmath>

namespace lslam {

namespace {

// The shorter way round a ring of n cells from a to b.
double WrappedDelta(double a, double b, int n) {
  const double d = std::fmod(std::fabs(a - b), static_cast<double>(n));
  return std::min(d, n - d);
}

}  // namespace

double PoseCellDistance(const PoseCellPosition& a, const PoseCellPosition& b, int dim_xy, int dim_th) {
  const double dx = WrappedDelta(a.x, b.x, dim_xy);
  const double dy = WrappedDelta(a.y, b.y, dim_xy);
  const double dt = WrappedDelta(a.th, b.th, dim_th);
  return std::sqrt(dx * dx + dy * dy + dt * dt);
}

}  // namespace lslam
