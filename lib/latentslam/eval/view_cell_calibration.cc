#include "latentslam/eval/view_cell_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "latentslam/eval/loop_closure_metrics.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {

// The (1 - refused) quantile: at most `refused` of the values are above it.
double UncertaintyLimit(std::vector<float> u, double refused) {
  std::sort(u.begin(), u.end());
  const size_t keep = size_t(std::ceil((1.0 - refused) * double(u.size())));
  return u[std::clamp<size_t>(keep, 1, u.size()) - 1];
}

}  // namespace

ViewCellCalibration CalibrateViewCells(const std::vector<CalibrationRecording>& recordings, const CalibrationRule& rule,
                                       const EvalOptions& eval) {
  ViewCellCalibration c;
  double limit = 0;  // the highest of the recordings' own quantiles
  for (const CalibrationRecording& r : recordings) {
    const size_t n = size_t(r.descriptors.rows());
    if (r.uncertainty.size() != n || r.timestamps.size() != n ||
        (!r.groundtruth.empty() && r.groundtruth.size() != n)) {
      throw std::invalid_argument(r.name +
                                  ": descriptors, uncertainties, timestamps and ground truth differ in length");
    }
    if (n > 0) limit = std::max(limit, UncertaintyLimit(r.uncertainty, rule.refused_fraction));
    c.frames += int(n);
  }
  if (c.frames == 0) throw std::invalid_argument("calibration: no frames");
  c.latent_max_uncertainty = rule.given_max_uncertainty ? *rule.given_max_uncertainty : limit;

  std::vector<std::pair<double, bool>> scored;  // (distance to the nearest earlier view, true)
  for (const CalibrationRecording& r : recordings) {
    if (r.groundtruth.empty()) continue;
    Eigen::MatrixXf unit = r.descriptors;
    for (Eigen::Index i = 0; i < unit.rows(); ++i) unit.row(i) /= std::max(unit.row(i).norm(), 1e-12f);
    size_t oldest = 0;  // frames before it are older than exclude_recent_s
    for (size_t i = 0; i < r.timestamps.size(); ++i) {
      while (oldest < i && r.timestamps[i] - r.timestamps[oldest] >= eval.exclude_recent_s) ++oldest;
      bool revisit = false;
      for (size_t j = 0; j < oldest && !revisit; ++j) revisit = SamePlace(r.groundtruth[i], r.groundtruth[j], eval);
      c.revisits += revisit;
      if (r.uncertainty[i] > c.latent_max_uncertainty) continue;  // no view: matches nothing
      double best = std::numeric_limits<double>::infinity();
      size_t nearest = 0;
      for (size_t j = 0; j < oldest; ++j) {
        if (r.uncertainty[j] > c.latent_max_uncertainty) continue;
        const double d = 1.0 - double(unit.row(Eigen::Index(i)).dot(unit.row(Eigen::Index(j))));
        if (d < best) best = d, nearest = j;
      }
      if (std::isfinite(best)) scored.emplace_back(best, SamePlace(r.groundtruth[i], r.groundtruth[nearest], eval));
    }
  }
  if (scored.empty()) {
    throw DataError(
        "calibration: no frame with ground truth has an earlier view to match (the threshold needs "
        "tuning recordings with ground truth, longer than " +
        std::to_string(eval.exclude_recent_s) + " s)");
  }
  c.scored = int(scored.size());
  std::vector<PrPoint>& curve = c.curve;
  PrecisionRecallCurve(scored, c.revisits, curve);
  const PrPoint* best = nullptr;
  if (rule.given_threshold) {  // the curve's point at it: the matches at most that far apart
    c.latent_threshold = *rule.given_threshold;
    for (const PrPoint& p : curve) {
      if (p.threshold <= c.latent_threshold) best = &p;
    }
    c.precision = best ? best->precision : 1, c.recall = best ? best->recall : 0;
    return c;
  }
  const auto f1 = [](const PrPoint& p) {
    return p.precision + p.recall > 0 ? 2 * p.precision * p.recall / (p.precision + p.recall) : 0.0;
  };
  for (const PrPoint& p : curve) {
    if (p.precision >= rule.min_precision && (best == nullptr || f1(p) > f1(*best))) best = &p;
  }
  if (best != nullptr) {
    c.latent_threshold = best->threshold, c.precision = best->precision, c.recall = best->recall;
  } else {
    c.latent_threshold = 0.5 * curve.front().threshold, c.precision = 1, c.recall = 0;
  }
  return c;
}

}  // namespace lslam
