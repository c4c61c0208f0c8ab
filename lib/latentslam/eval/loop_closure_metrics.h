// Loop-closure precision and recall of a run against ground truth (lslam-eval).
//
// Each frame the runtime reports its nearest existing view cell and the distance to it. A frame
// whose nearest cell was made within the last exclude_recent_s seconds is a local match (the same
// place, seen on), counted apart. Otherwise, at threshold t, a frame with distance <= t is a
// match; it is true when the ground-truth pose where that cell was made is within match_radius_m
// and match_heading_deg of the frame's pose, false otherwise (a far merge when the two places are
// more than far_merge_m apart). A frame is a revisit when an earlier pose, older than
// exclude_recent_s, is within the same radius and heading: a place the run could have
// recognised. Precision = true / matches; recall = true / revisits. Sweeping t over the logged
// distances gives the whole precision-recall curve from one run. Only frames stamped within the
// config's query window are scored (revisits, matches); all are places to revisit.
#pragma once

#include <utility>
#include <vector>

#include "latentslam/eval/eval_options.h"
#include "latentslam/io/frame_log.h"
#include "latentslam/slam/motion.h"

namespace lslam {

// A frame as the run logged it (frames.jsonl: its cell, whether new, the nearest earlier cell and
// the distance to it; the timestamp on the flight's clock) and where the ground truth puts it.
struct FrameObservation {
  FrameLogRow logged;
  Pose2 groundtruth;
};

struct PrPoint {
  double threshold, precision, recall;
};

struct LoopClosureMetrics {
  int frames = 0;
  int revisits = 0;
  int local_matches = 0;       // at the run's threshold
  int loaded_map_matches = 0;  // at the run's threshold, onto a cell of a --load-map map (not scored)
  int matches = 0, true_matches = 0, false_matches = 0, far_merges = 0;  // at the run's threshold
  double precision = 0, recall = 0;  // at the run's threshold (precision 1 with no match)
  std::vector<PrPoint> curve;        // increasing threshold
  double pr_auc = 0;                 // area under precision(recall), trapezoids from recall 0
};

// Whether two ground-truth poses are one place: within match_radius_m and match_heading_deg.
bool SamePlace(const Pose2& a, const Pose2& b, const EvalOptions& config);

// The precision-recall curve of scored decisions (distance, correct), accepting those with
// distance <= t for every t among the distances, recall over `positives`; returns the area under
// it (trapezoids from recall 0, precision 1). Ties are accepted together.
double PrecisionRecallCurve(std::vector<std::pair<double, bool>> scored, int positives, std::vector<PrPoint>& curve);

// `threshold` is the run's own match threshold. Cells 0 .. loaded_cells - 1 came from a map the
// run continued (--load-map): where they were made is unknown here, so a frame whose nearest cell
// is one of them is counted in loaded_map_matches (at the threshold) and not scored; the run's
// own cells are made in order from loaded_cells on.
LoopClosureMetrics EvaluateLoopClosures(const std::vector<FrameObservation>& frames, double threshold,
                                        const EvalOptions& config, int loaded_cells = 0);

}  // namespace lslam
