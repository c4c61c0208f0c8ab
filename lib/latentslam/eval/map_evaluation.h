// One lslam-run output folder against the flight's ground truth: loop-closure precision/recall
// and its curve, map and raw-odometry error after the best similarity alignment, counts and
// latency (eval/report.h puts several side by side).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "latentslam/eval/eval_options.h"
#include "latentslam/eval/loop_closure_metrics.h"
#include "latentslam/io/flight.h"
#include "latentslam/slam/view_cell_kind.h"

namespace lslam {

// A loop closure the experience map accepted, checked against ground truth: the distance
// between where the platform was and where the experience it closed on was made. True within
// match_radius_m, false beyond far_merge_m, unclear between (or when the experience was made
// before this run, in a --load-map map).
enum class ClosureVerdict { kTrue, kFalse, kUnclear };
inline const config::Names<ClosureVerdict> kClosureVerdictNames = {
    {ClosureVerdict::kTrue, "true"}, {ClosureVerdict::kFalse, "false"}, {ClosureVerdict::kUnclear, "unclear"}};
inline const char* Name(ClosureVerdict v) { return config::NameOf(v, kClosureVerdictNames); }

struct ClosureCheck {
  int64_t frame = 0;
  int experience = -1;
  double groundtruth_distance_m = -1;  // -1: unknown
  ClosureVerdict verdict = ClosureVerdict::kUnclear;
};

struct MapEvaluation {
  std::string name;  // the run folder's name
  ViewCellKind kind = ViewCellKind::kLatent;
  double threshold = 0;
  LoopClosureMetrics loops;
  // Frames with no view (view_cell -1 in frames.jsonl: the uncertainty limit refused them).
  int frames_without_view = 0;
  double map_rms = 0, map_max = 0, odometry_rms = 0, odometry_max = 0;
  // Dead reckoning: the run's own odometry handling (resets bridged) over the same frames,
  // with no loop closures; the baseline a map must beat.
  double dead_reckoning_rms = 0, dead_reckoning_max = 0;
  // map_rms / dead_reckoning_rms; none when dead reckoning is within 1 um of the ground truth
  // (a dataset whose odometry is its ground truth, as TUM's and EuRoC's imports: the ratio would
  // divide by rounding).
  std::optional<double> RatioToDeadReckoning() const;
  // The shapes: the map's and dead reckoning's RMS error after the best similarity (scaled too),
  // whatever `alignment` says. Closures cannot observe the odometry's scale error, so a rigid
  // error mixes scale and shape; this one is the shape alone.
  double map_shape_rms = 0, dead_reckoning_shape_rms = 0;
  // The nodes: each experience made in this run where the map finally put it, under the map's
  // alignment, against the ground truth of the frame it was made at.
  int nodes = 0;
  double node_rms = 0, node_max = 0;
  // How far each frame lay from the experience it was reckoned from (|offset| in frames.jsonl):
  // a long stretch flown on one old experience has no node of its own.
  double offset_p50 = 0, offset_p95 = 0, offset_max = 0;
  std::vector<ClosureCheck> closures;
  int true_closures = 0, false_closures = 0, unclear_closures = 0;
  std::vector<Eigen::Vector2d> groundtruth, map_aligned, dead_reckoning_aligned;  // per frame, for the overlay
  nlohmann::json summary;  // the run's summary.json (counts, latency)
  nlohmann::json ToJson() const;
};

// Throws DataError naming the file when the run folder lacks a file or it does not fit the
// flight (other frame count, frames outside the flight).
MapEvaluation EvaluateMap(const std::filesystem::path& run_dir, const FlightReader& flight, const EvalOptions& config);

}  // namespace lslam
