#include "latentslam/eval/loop_closure_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lslam {

bool SamePlace(const Pose2& a, const Pose2& b, const EvalOptions& c) {
  return std::hypot(a.x - b.x, a.y - b.y) <= c.match_radius_m &&
         std::abs(WrapAngle(a.yaw - b.yaw)) <= c.match_heading_deg * kPi / 180.0;
}

double PrecisionRecallCurve(std::vector<std::pair<double, bool>> scored, int positives, std::vector<PrPoint>& curve) {
  std::sort(scored.begin(), scored.end());
  curve.clear();
  int tp = 0, n = 0;
  double auc = 0, last_recall = 0, last_precision = 1;
  for (size_t k = 0; k < scored.size(); ++k) {
    ++n;
    tp += scored[k].second;
    if (k + 1 < scored.size() && scored[k + 1].first == scored[k].first) continue;
    const double precision = double(tp) / n, recall = positives > 0 ? double(tp) / positives : 0.0;
    auc += (recall - last_recall) * 0.5 * (precision + last_precision);
    curve.push_back({scored[k].first, precision, recall});
    last_recall = recall;
    last_precision = precision;
  }
  return auc;
}

LoopClosureMetrics EvaluateLoopClosures(const std::vector<FrameObservation>& f, double threshold, const EvalOptions& c,
                                        int loaded_cells) {
  LoopClosureMetrics m;
  m.frames = int(f.size());
  // Where and when each view cell was made (-1: in the loaded map, before the run).
  std::vector<int> made_at(size_t(std::max(loaded_cells, 0)), -1);
  for (size_t i = 0; i < f.size(); ++i) {
    if (f[i].logged.new_cell) {
      if (f[i].logged.view_cell != int(made_at.size()))
        throw std::invalid_argument("view cells must be made in order 0, 1, ...");
      made_at.push_back(int(i));
    }
  }
  struct Candidate {
    double distance;
    bool correct, far;
  };
  std::vector<Candidate> candidates;
  size_t oldest = 0;  // frames before this index are older than exclude_recent_s
  for (size_t i = 0; i < f.size(); ++i) {
    const FrameLogRow& q = f[i].logged;
    while (oldest < i && q.timestamp - f[oldest].logged.timestamp >= c.exclude_recent_s) ++oldest;
    if (!(q.timestamp >= c.queries_from_s && q.timestamp < c.queries_to_s)) continue;  // not a query
    // Revisit: an older pose at the same place (frames [0, oldest) are old enough).
    for (size_t j = 0; j < oldest; ++j) {
      if (SamePlace(f[i].groundtruth, f[j].groundtruth, c)) {
        ++m.revisits;
        break;
      }
    }
    const int cell = q.best_cell;
    if (cell < 0) continue;
    if (cell >= int(made_at.size())) throw std::invalid_argument("best_cell refers to a cell not made yet");
    if (made_at[size_t(cell)] < 0) {
      if (q.distance <= threshold) ++m.loaded_map_matches;
      continue;
    }
    const FrameObservation& origin = f[size_t(made_at[size_t(cell)])];
    if (q.timestamp - origin.logged.timestamp < c.exclude_recent_s) {
      if (q.distance <= threshold) ++m.local_matches;
      continue;
    }
    const bool correct = SamePlace(f[i].groundtruth, origin.groundtruth, c);
    const bool far = std::hypot(f[i].groundtruth.x - origin.groundtruth.x, f[i].groundtruth.y - origin.groundtruth.y) >
                     c.far_merge_m;
    candidates.push_back({q.distance, correct, far});
    if (q.distance <= threshold) {
      ++m.matches;
      correct ? ++m.true_matches : ++m.false_matches;
      if (!correct && far) ++m.far_merges;
    }
  }
  m.precision = m.matches > 0 ? double(m.true_matches) / m.matches : 1.0;
  m.recall = m.revisits > 0 ? double(m.true_matches) / m.revisits : 0.0;

  std::vector<std::pair<double, bool>> scored;
  for (const Candidate& k : candidates) scored.emplace_back(k.distance, k.correct);
  m.pr_auc = PrecisionRecallCurve(std::move(scored), m.revisits, m.curve);
  return m;
}

}  // namespace lslam
