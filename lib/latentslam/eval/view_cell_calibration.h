// The latent view cells' two numbers chosen for one model from its own descriptors on tuning
// recordings, by one rule (docs/evaluation.md, "Calibration"), so that they travel with the model
// (its metadata, lib/latentslam/io/model_metadata.h) instead of being re-tuned by hand:
//   - the uncertainty limit is the (1 - refused_fraction) quantile of the frames' uncertainty
//     (the mean of the posterior's std) in each tuning recording, the highest of them: no
//     recording loses more than refused_fraction of its frames to the limit, however uncertain
//     the model is of its images compared with the others' (real video beside synthetic
//     flights: one pooled quantile let a model refuse nearly every frame of a real recording);
//   - each frame with ground truth is matched to its nearest earlier frame of the same recording
//     (a view, older than exclude_recent_s) by cosine distance; a match is true when the two
//     ground-truth poses are within match_radius_m and match_heading_deg (the evaluation's own
//     test, loop_closure_metrics.h), and recall is over the revisits. The match threshold is the
//     distance that maximises F1 (the harmonic mean of precision and recall) among those whose
//     precision is at least min_precision: the view cells recall what they can, and the closure
//     gate behind them (experience_map.h) turns down the false matches that come with it. With
//     no such distance it is half the closest match's: nothing matches across places.
// Cosine distances depend on how a model spreads its descriptors, so two models get two
// thresholds; recordings without ground truth count for the uncertainty limit only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "latentslam/eval/eval_options.h"
#include "latentslam/eval/loop_closure_metrics.h"
#include "latentslam/slam/motion.h"

namespace lslam {

struct CalibrationRecording {
  std::string name;
  Eigen::MatrixXf descriptors;     // frames x dimensions (the posterior means)
  std::vector<float> uncertainty;  // per frame
  std::vector<double> timestamps;  // seconds, increasing
  std::vector<Pose2> groundtruth;  // per frame, or empty (no ground truth)
};

struct CalibrationRule {
  double refused_fraction = 0.05;  // of each tuning recording's frames, at most: no view
  double min_precision = 0.5;      // of the nearest-earlier-frame matches at the threshold
  // Given values, used instead of the two choices above (a wider search chose them, such as
  // tools/experiments/tune.sh with the back end behind the view cells); the recordings still
  // measure the precision and recall at the given threshold and limit.
  std::optional<double> given_threshold, given_max_uncertainty;
};

struct ViewCellCalibration {
  double latent_threshold = 0;
  double latent_max_uncertainty = 0;
  // What the rule saw: frames, the matches scored (frames with ground truth and an earlier view),
  // and at the threshold the precision and the recall over the revisits.
  int frames = 0, scored = 0, revisits = 0;
  double precision = 1, recall = 0;
  std::vector<PrPoint> curve;  // the nearest-earlier-view matches' precision and recall by threshold
};

// Throws std::invalid_argument when a recording's sizes disagree or there are no frames.
ViewCellCalibration CalibrateViewCells(const std::vector<CalibrationRecording>& recordings, const CalibrationRule& rule,
                                       const EvalOptions& eval);

}  // namespace lslam
