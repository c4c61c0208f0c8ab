#include "latentslam/eval/map_evaluation.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "latentslam/io/frame_log.h"
#include "latentslam/io/map_file.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/slam/dead_reckoning.h"
#include "latentslam/slam/map_track.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/util/alignment.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"
#include "latentslam/util/utf8.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

Json ReadJsonFile(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw DataError(p.string() + ": missing (not an lslam-run output folder?)");
  const Json j = Json::parse(in, nullptr, false);
  if (j.is_discarded()) throw DataError(p.string() + ": not valid JSON");
  return j;
}

// The run's odometry handling over the logged frames (rows of the flight), no loop closures.
std::vector<Eigen::Vector2d> DeadReckoningTrack(const FlightTracks& t, const std::vector<int>& rows,
                                                const OdometryOptions& options) {
  DeadReckoning dr(options);
  std::vector<Eigen::Vector2d> track;
  const int actions = int(t.actions.cols());
  for (const int row : rows) {
    const float* prev = row > 0 && actions > 0 ? &t.actions(row - 1, 0) : nullptr;
    dr.Step({t.odometry(row, 0), t.odometry(row, 1), t.odometry(row, 3)}, prev, actions);
    track.emplace_back(dr.pose().x, dr.pose().y);
  }
  return track;
}

std::vector<ClosureCheck> CheckClosures(const std::vector<FrameObservation>& frames, const EvalOptions& c) {
  std::vector<int> made_at;  // experience -> index into frames where it was made (-1: before the run)
  std::vector<ClosureCheck> out;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameLogRow& row = frames[i].logged;
    const int e = row.experience;
    if (e >= int(made_at.size())) made_at.resize(size_t(e) + 1, -1);
    if (row.new_experience && e >= 0) made_at[size_t(e)] = int(i);
    if (!row.loop_closure) continue;
    ClosureCheck k;
    k.frame = row.frame;
    k.experience = e;
    const int j = e >= 0 ? made_at[size_t(e)] : -1;
    const auto xy = [&](size_t f) { return Eigen::Vector2d(frames[f].groundtruth.x, frames[f].groundtruth.y); };
    if (j >= 0) k.groundtruth_distance_m = (xy(i) - xy(size_t(j))).norm();
    k.verdict = j < 0                                          ? ClosureVerdict::kUnclear
                : k.groundtruth_distance_m <= c.match_radius_m ? ClosureVerdict::kTrue
                : k.groundtruth_distance_m > c.far_merge_m     ? ClosureVerdict::kFalse
                                                               : ClosureVerdict::kUnclear;
    out.push_back(k);
  }
  return out;
}

}  // namespace

namespace {

// The view cells a run that continued a saved map (--load-map) started with (0 for a new map).
int LoadedViewCells(const fs::path& dir, const nlohmann::json& summary, const MapSnapshot& map) {
  if (!summary.contains("loaded_map")) return 0;
  try {
    const int cells = int(JsonInteger(summary["loaded_map"].at("view_cells"), 0, map.view_cells()));
    JsonInteger(summary["loaded_map"].at("experiences"), 0, (long long)map.experiences.size());
    return cells;
  } catch (const std::exception& e) {
    throw DataError((dir / "summary.json").string() + ": loaded_map: " + Printable(e.what(), 200) +
                    " (more than map.json holds?)");
  }
}

// The config the map was made with (map.json's parameters), of the map's view-cell kind.
SlamConfig MadeWith(const std::string& map_path, ViewCellKind kind) {
  config::Document doc;
  doc.json = ReadMapParameters(map_path);
  doc.origin.file = map_path + " (parameters)";
  SlamConfig c = config::Parse<SlamConfig>(doc);
  c.view_cells.kind = kind;
  return c;
}

// frames.jsonl, checked against the flight and the view cells' order, with each frame's
// ground truth.
struct LoggedFrames {
  std::vector<FrameObservation> observations;
  int without_view = 0;
};

LoggedFrames ReadLoggedFrames(const fs::path& dir, const FlightReader& flight, int loaded_cells) {
  const FlightTracks& t = flight.tracks();
  LoggedFrames out;
  const fs::path log_path = dir / "frames.jsonl";
  int line_no = 0, cells = loaded_cells;
  for (const FrameLogRow& row : ReadFrameLog(log_path)) {
    ++line_no;
    if (row.frame < 0 || size_t(row.frame) >= flight.size()) {
      throw DataError(log_path.string() + ": line " + std::to_string(line_no) + ": frame " + std::to_string(row.frame) +
                      " is not a frame of " + flight.path().string() + " (" + std::to_string(flight.size()) +
                      " frames): another flight?");
    }
    // View cells are made in order after the loaded ones; a frame's nearest cell existed before it.
    const auto bad = [&](const std::string& what) {
      return DataError(log_path.string() + ": line " + std::to_string(line_no) + ": " + what);
    };
    if (row.new_cell && row.view_cell != cells) {
      throw bad("new view cell " + std::to_string(row.view_cell) + ", but the next is " + std::to_string(cells) +
                (loaded_cells > 0 ? " (after the " + std::to_string(loaded_cells) + " of the loaded map)" : ""));
    }
    if (row.best_cell >= cells) {
      throw bad("best_cell " + std::to_string(row.best_cell) + " did not exist yet (" + std::to_string(cells) +
                " cells)");
    }
    cells += row.new_cell ? 1 : 0;
    if (row.view_cell >= cells) throw bad("view_cell " + std::to_string(row.view_cell) + " does not exist");
    FrameObservation o{row, {t.groundtruth(row.frame, 0), t.groundtruth(row.frame, 1), t.groundtruth(row.frame, 3)}};
    o.logged.timestamp = t.timestamps[size_t(row.frame)];  // the flight's clock (older logs have none)
    out.observations.push_back(o);
    out.without_view += row.view_cell < 0 ? 1 : 0;
  }
  if (out.observations.size() < 2) throw DataError(log_path.string() + ": fewer than two frames");
  return out;
}

// The experiences made in this run against the ground truth where they were made (under the
// map's alignment `to_gt`), and the frames' offsets from their experience.
void ScoreNodes(const MapSnapshot& map, const LoggedFrames& logged, const Similarity2& to_gt, MapEvaluation& r) {
  std::vector<double> offsets;
  double sum = 0;
  for (size_t i = 0; i < logged.observations.size(); ++i) {
    const FrameLogRow& row = logged.observations[i].logged;
    offsets.push_back(std::hypot(row.offset.x, row.offset.y));
    if (!row.new_experience) continue;
    const Pose2& p = map.experiences[size_t(row.experience)].pose;
    const double d = (to_gt.Apply(Eigen::Vector2d(p.x, p.y)) - r.groundtruth[i]).norm();
    sum += d * d;
    r.node_max = std::max(r.node_max, d);
    ++r.nodes;
  }
  r.node_rms = r.nodes > 0 ? std::sqrt(sum / r.nodes) : 0.0;
  std::sort(offsets.begin(), offsets.end());
  const auto at = [&](double q) { return offsets[size_t(std::lround(q * double(offsets.size() - 1)))]; };
  r.offset_p50 = at(0.5), r.offset_p95 = at(0.95), r.offset_max = offsets.back();
}

// The map's, the raw odometry's and dead reckoning's error after the best alignment to the ground
// truth (and after the best similarity, for the shapes), with the aligned tracks; each frame where
// the relaxed map finally put it; the nodes.
void ScoreTracks(const fs::path& dir, const MapSnapshot& map, const FlightTracks& t, const LoggedFrames& logged,
                 const SlamConfig& made_with, const EvalOptions& config, MapEvaluation& r) {
  std::vector<int> experience_of_frame, rows;
  std::vector<Pose2> offset_of_frame;
  std::vector<Eigen::Vector2d> odometry;
  for (const FrameObservation& o : logged.observations) {
    const FrameLogRow& row = o.logged;
    if (row.experience < 0 || size_t(row.experience) >= map.experiences.size())
      throw DataError((dir / "frames.jsonl").string() + ": experience out of range");
    experience_of_frame.push_back(row.experience);
    offset_of_frame.push_back(row.offset);
    r.groundtruth.emplace_back(o.groundtruth.x, o.groundtruth.y);
    odometry.emplace_back(t.odometry(row.frame, 0), t.odometry(row.frame, 1));
    rows.push_back(int(row.frame));
  }
  // Each frame where the final map puts it (slam/map_track.h), as lslam-run's summary scores it.
  const std::vector<Eigen::Vector2d> mapped =
      Positions(FinalMapTrack(map.experiences, experience_of_frame, offset_of_frame));
  const Alignment kind = config.alignment;
  const TrackAlignment m = AlignTrack(mapped, r.groundtruth, kind);
  const AlignmentError oe = AlignTrack(odometry, r.groundtruth, kind).error;
  const Similarity2& to_gt = m.transform;
  r.map_rms = m.error.rms, r.map_max = m.error.max, r.odometry_rms = oe.rms, r.odometry_max = oe.max;
  for (const auto& p : mapped) r.map_aligned.push_back(to_gt.Apply(p));
  r.map_shape_rms = AlignTrack(mapped, r.groundtruth, Alignment::kSimilarity).error.rms;
  ScoreNodes(map, logged, to_gt, r);

  const std::vector<Eigen::Vector2d> dr = DeadReckoningTrack(t, rows, made_with.odometry);
  const TrackAlignment d = AlignTrack(dr, r.groundtruth, kind);
  r.dead_reckoning_rms = d.error.rms, r.dead_reckoning_max = d.error.max;
  for (const auto& p : dr) r.dead_reckoning_aligned.push_back(d.transform.Apply(p));
  r.dead_reckoning_shape_rms = AlignTrack(dr, r.groundtruth, Alignment::kSimilarity).error.rms;
}

}  // namespace

MapEvaluation EvaluateMap(const fs::path& dir, const FlightReader& flight, const EvalOptions& config) {
  MapEvaluation r;
  r.name = dir.filename().string();
  if (r.name.empty()) r.name = dir.parent_path().filename().string();
  CheckRunFolder(dir);  // one finished run, not a mix (io/run_manifest.h)
  const std::string map_path = (dir / "map.json").string();
  const MapSnapshot map = ReadMapFile(map_path);
  r.summary = ReadJsonFile(dir / "summary.json");
  const FlightTracks& t = flight.tracks();
  if (!t.has_groundtruth())
    throw DataError(flight.path().string() + ": /groundtruth/pose: missing; evaluation needs it");
  CheckRunFlight(dir, r.summary, flight);
  const int loaded_cells = LoadedViewCells(dir, r.summary, map);
  r.kind = map.kind;
  const SlamConfig made_with = MadeWith(map_path, map.kind);
  r.threshold = MatchThreshold(made_with.view_cells);
  const LoggedFrames logged = ReadLoggedFrames(dir, flight, loaded_cells);
  r.frames_without_view = logged.without_view;
  r.loops = EvaluateLoopClosures(logged.observations, r.threshold, config, loaded_cells);
  ScoreTracks(dir, map, t, logged, made_with, config, r);
  r.closures = CheckClosures(logged.observations, config);
  for (const ClosureCheck& c : r.closures) {
    (c.verdict == ClosureVerdict::kTrue    ? r.true_closures
     : c.verdict == ClosureVerdict::kFalse ? r.false_closures
                                           : r.unclear_closures)++;
  }
  return r;
}

std::optional<double> MapEvaluation::RatioToDeadReckoning() const {
  if (!(dead_reckoning_rms > 1e-6)) return std::nullopt;
  return map_rms / dead_reckoning_rms;
}

Json MapEvaluation::ToJson() const {
  Json curve = Json::array();
  for (const auto& p : loops.curve) curve.push_back({p.threshold, p.precision, p.recall});
  Json closure_list = Json::array();
  for (const auto& c : closures) {
    closure_list.push_back({{"frame", c.frame},
                            {"experience", c.experience},
                            {"groundtruth_distance_m", c.groundtruth_distance_m},
                            {"verdict", Name(c.verdict)}});
  }
  return {{"name", name},
          {"view_cells", Name(kind)},
          {"threshold", threshold},
          {"frames", loops.frames},
          {"frames_without_view", frames_without_view},
          {"frames_without_view_fraction", loops.frames > 0 ? double(frames_without_view) / loops.frames : 0.0},
          {"revisits", loops.revisits},
          {"matches", loops.matches},
          {"true_matches", loops.true_matches},
          {"false_matches", loops.false_matches},
          {"far_merges", loops.far_merges},
          {"local_matches", loops.local_matches},
          {"loaded_map_matches", loops.loaded_map_matches},
          {"precision", loops.precision},
          {"recall", loops.recall},
          {"pr_auc", loops.pr_auc},
          {"map_error_m", {{"rms", map_rms}, {"max", map_max}}},
          {"odometry_error_m", {{"rms", odometry_rms}, {"max", odometry_max}}},
          {"dead_reckoning_error_m", {{"rms", dead_reckoning_rms}, {"max", dead_reckoning_max}}},
          {"map_rms_vs_dead_reckoning", RatioToDeadReckoning() ? Json(*RatioToDeadReckoning()) : Json()},
          {"shape_error_m", {{"map", map_shape_rms}, {"dead_reckoning", dead_reckoning_shape_rms}}},
          {"node_error_m",
           {{"nodes", nodes},
            {"rms", node_rms},
            {"max", node_max},
            {"vs_map", map_rms > 0 ? Json(node_rms / map_rms) : Json()}}},
          {"offset_m", {{"p50", offset_p50}, {"p95", offset_p95}, {"max", offset_max}}},
          {"accepted_closures",
           {{"true", true_closures}, {"false", false_closures}, {"unclear", unclear_closures}, {"list", closure_list}}},
          {"counts",
           {{"view_cells", summary.value("view_cells", Json(0))},
            {"experiences", summary.value("experiences", Json(0))},
            {"links", summary.value("links", Json(0))},
            {"loop_closures", summary.value("loop_closures", Json(0))}}},
          {"latency_ms", summary.value("latency_ms", Json::object())},
          {"pr_curve", curve}};
}

}  // namespace lslam
