// A frame source's rate: measured from its timestamps, or given, and checked.
#pragma once

#include <vector>

namespace lslam {

// 1 / the median interval between timestamps, or `fallback` when there is none.
double MedianRate(const std::vector<double>& t, double fallback);
// std::invalid_argument naming `what` unless hz is positive and finite.
void CheckRate(double hz, const char* what);

}  // namespace lslam
