#include "latentslam/source/frame_rate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "latentslam/util/text.h"

namespace lslam {

double MedianRate(const std::vector<double>& t, double fallback) {
  if (t.size() < 2) return fallback;
  std::vector<double> dt(t.size() - 1);
  for (size_t i = 0; i + 1 < t.size(); ++i) dt[i] = t[i + 1] - t[i];
  const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  return std::isfinite(*mid) && *mid > 0 ? 1.0 / *mid : fallback;
}

void CheckRate(double hz, const char* what) {
  if (!std::isfinite(hz) || hz <= 0) {
    throw std::invalid_argument(std::string(what) + " must be positive, got " + NumberText(hz));
  }
}

}  // namespace lslam
