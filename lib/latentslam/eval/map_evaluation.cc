#include "latentslam/eval/map_evaluation.h"

#include <fstream>

#include "latentslam/util/alignment.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"
#include "latentslam/util/utf8.h"
#include "latentslam/io/frame_log.h"
#include "latentslam/io/map_file.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/slam/dead_reckoning.h"
#include "latentslam/slam/slam_config.h"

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

std::vector<ClosureCheck> CheckClosures(const std::vector<FrameLogRow>& log, const std::vector<Eigen::Vector2d>& gt,
                                        const EvalOptions& c) {
  std::vector<int> made_at;  // experience -> index into log where it was made (-1: before the run)
  std::vector<ClosureCheck> out;
  for (size_t i = 0; i < log.size(); ++i) {
    const int e = log[i].experience;
    if (e >= int(made_at.size())) made_at.resize(size_t(e) + 1, -1);
    if (log[i].new_experience && e >= 0) made_at[size_t(e)] = int(i);
    if (!log[i].loop_closure) continue;
    ClosureCheck k;
    k.frame = log[i].frame;
    k.experience = e;
    const int j = e >= 0 ? made_at[size_t(e)] : -1;
    if (j >= 0) k.groundtruth_distance_m = (gt[i] - gt[size_t(j)]).norm();
    k.verdict = j < 0 ? "unclear"
                : k.groundtruth_distance_m <= c.match_radius_m ? "true"
                : k.groundtruth_distance_m > c.far_merge_m   ? "false"
                                                              : "unclear";
    out.push_back(k);
  }
  return out;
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
  if (!t.has_groundtruth()) throw DataError(flight.path().string() + ": /groundtruth/pose: missing; evaluation needs it");
  CheckRunFlight(dir, r.summary, flight);
  // A run that continued a saved map (--load-map) started with its view cells and experiences.
  int loaded_cells = 0;
  if (r.summary.contains("loaded_map")) {
    try {
      loaded_cells = int(JsonInteger(r.summary["loaded_map"].at("view_cells"), 0, map.view_cells()));
      JsonInteger(r.summary["loaded_map"].at("experiences"), 0, (long long)map.experiences.size());
    } catch (const std::exception& e) {
      throw DataError((dir / "summary.json").string() + ": loaded_map: " + Printable(e.what(), 200) +
                      " (more than map.json holds?)");
    }
  }
  r.kind = map.kind;
  SlamConfig made_with;
  {
    config::Document doc;
    doc.json = ReadMapParameters(map_path);
    doc.origin.file = map_path + " (parameters)";
    made_with = config::Parse<SlamConfig>(doc);
    made_with.view_cells.kind = map.kind;
    r.threshold = MatchThreshold(made_with.view_cells);
  }
  std::vector<FrameObservation> frames;
  std::vector<int> rows, experience;
  std::vector<FrameLogRow> log;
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
      throw bad("best_cell " + std::to_string(row.best_cell) + " did not exist yet (" + std::to_string(cells) + " cells)");
    }
    cells += row.new_cell ? 1 : 0;
    if (row.view_cell >= cells) throw bad("view_cell " + std::to_string(row.view_cell) + " does not exist");
    FrameObservation o;
    o.timestamp = t.timestamps[size_t(row.frame)];
    o.groundtruth = {t.groundtruth(row.frame, 0), t.groundtruth(row.frame, 1), t.groundtruth(row.frame, 3)};
    o.view_cell = row.view_cell;
    o.new_cell = row.new_cell;
    o.best_cell = row.best_cell;
    o.distance = row.distance;
    frames.push_back(o);
    r.frames_without_view += row.view_cell < 0 ? 1 : 0;
    rows.push_back(int(row.frame));
    experience.push_back(row.experience);
    log.push_back(row);
  }
  if (frames.size() < 2) throw DataError((dir / "frames.jsonl").string() + ": fewer than two frames");
  r.loops = EvaluateLoopClosures(frames, r.threshold, config, loaded_cells);

  // Map error: each frame's experience, where the relaxed map finally put it.
  const auto& exps = map.experiences;
  std::vector<Eigen::Vector2d> mapped, odometry;
  for (size_t i = 0; i < frames.size(); ++i) {
    const int e = experience[i];
    if (e < 0 || size_t(e) >= exps.size()) throw DataError((dir / "frames.jsonl").string() + ": experience out of range");
    const Pose2& o = log[i].offset;
    const Pose2 p = Apply(exps[size_t(e)].pose, Motion{o.x, o.y, o.yaw});
    mapped.emplace_back(p.x, p.y);
    r.groundtruth.emplace_back(frames[i].groundtruth.x, frames[i].groundtruth.y);
    odometry.emplace_back(t.odometry(rows[i], 0), t.odometry(rows[i], 1));
  }
  const Alignment kind = config.alignment == "similarity" ? Alignment::kSimilarity : Alignment::kRigid;
  const Similarity2 to_gt = Align(mapped, r.groundtruth, kind);
  const AlignmentError me = ResidualError(to_gt, mapped, r.groundtruth);
  const AlignmentError oe = ResidualError(Align(odometry, r.groundtruth, kind), odometry, r.groundtruth);
  r.map_rms = me.rms, r.map_max = me.max, r.odometry_rms = oe.rms, r.odometry_max = oe.max;
  for (const auto& p : mapped) r.map_aligned.push_back(to_gt.Apply(p));

  const std::vector<Eigen::Vector2d> dr = DeadReckoningTrack(t, rows, made_with.odometry);
  const Similarity2 dr_to_gt = Align(dr, r.groundtruth, kind);
  const AlignmentError de = ResidualError(dr_to_gt, dr, r.groundtruth);
  r.dead_reckoning_rms = de.rms, r.dead_reckoning_max = de.max;
  for (const auto& p : dr) r.dead_reckoning_aligned.push_back(dr_to_gt.Apply(p));

  r.closures = CheckClosures(log, r.groundtruth, config);
  for (const ClosureCheck& c : r.closures) {
    (c.verdict == "true" ? r.true_closures : c.verdict == "false" ? r.false_closures : r.unclear_closures)++;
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
    closure_list.push_back({{"frame", c.frame}, {"experience", c.experience},
                            {"groundtruth_distance_m", c.groundtruth_distance_m}, {"verdict", c.verdict}});
  }
  return {{"name", name},
          {"view_cells", kind},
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
          {"accepted_closures", {{"true", true_closures}, {"false", false_closures}, {"unclear", unclear_closures},
                                 {"list", closure_list}}},
          {"counts", {{"view_cells", summary.value("view_cells", Json(0))}, {"experiences", summary.value("experiences", Json(0))},
                      {"links", summary.value("links", Json(0))}, {"loop_closures", summary.value("loop_closures", Json(0))}}},
          {"latency_ms", summary.value("latency_ms", Json::object())},
          {"pr_curve", curve}};
}

}  // namespace lslam
