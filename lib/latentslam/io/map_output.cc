#include "latentslam/io/map_output.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <stdexcept>

#include "latentslam/io/map_file.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/io/trajectory_export.h"
#include "latentslam/slam/map_track.h"
#include "latentslam/util/alignment.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/config.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/stop_signal.h"
#include "latentslam/util/utf8.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

Json Percentiles(std::vector<double> v) {
  if (v.empty()) return Json::object();
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1, size_t(std::floor(q * double(v.size() - 1) + 0.5)))];
  };
  return {{"p50", at(0.5)}, {"p95", at(0.95)}, {"max", v.back()}};
}

// The files lslam-run writes into its folder (summary.json lists the others).
const std::vector<std::string>& RunFileNames() {
  static const std::vector<std::string> names = {"summary.json",
                                                 "config.json",
                                                 "map.json",
                                                 "map.png",
                                                 "map.html",
                                                 "frames.jsonl",
                                                 "trajectory.csv",
                                                 "map.g2o",
                                                 "trajectory_online.tum",
                                                 "trajectory_online.kitti",
                                                 "trajectory_map.tum",
                                                 "trajectory_map.kitti",
                                                 "odometry.tum",
                                                 "odometry.kitti",
                                                 "groundtruth.tum",
                                                 "groundtruth.kitti"};
  return names;
}

// Whether `name` is one lslam-run writes, a temporary of one ("map.json.tmp-PID-N") or a staging
// folder (".staging-PID").
bool IsRunEntry(const std::string& name) {
  static const std::regex kTemporary(kTemporaryNamePattern), kStaging(kStagingNamePattern);
  std::smatch m;
  const std::string base = std::regex_match(name, m, kTemporary) ? m[1].str() : name;
  const auto& names = RunFileNames();
  return std::find(names.begin(), names.end(), base) != names.end() || std::regex_match(name, kStaging);
}

bool IsRunSummary(const fs::path& p) {
  std::ifstream in(p);
  const Json j = Json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("files") && j["files"].is_object();
}

}  // namespace

void CheckRunOutputFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  const std::string out = "--out " + Printable(dir.string(), 200);
  if (!fs::is_directory(dir, ec)) throw ConfigError(out + ": not a folder");
  bool any = false;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!IsRunEntry(name)) {
      throw ConfigError(out + ": holds " + Printable(name, 60) +
                        ", which lslam-run does not write: not an lslam-run "
                        "output folder (a run replaces the files of the one before); choose a new or empty folder");
    }
    any = any || (name.find(".tmp-") == std::string::npos && name.rfind(".staging-", 0) != 0);
  }
  if (!any) return;
  if (fs::exists(dir / "summary.json")) {
    if (!IsRunSummary(dir / "summary.json")) {
      throw ConfigError(out +
                        ": summary.json is not an lslam-run summary (no \"files\"): not an lslam-run output "
                        "folder, and a run would replace it; choose a new or empty folder");
    }
    return;
  }
  try {
    ReadMapParameters((dir / "map.json").string());  // a killed run's last saved map
  } catch (const DataError&) {
    throw ConfigError(out +
                      ": neither an lslam-run summary.json nor map.json: not an lslam-run output folder, and a "
                      "run would replace its files; choose a new or empty folder");
  }
}

namespace {
// Prepares `dir` for a new run (CheckRunOutputFolder first): removes the temporaries killed runs
// left (their staging folders go with StagedOutputs). The summary.json of a run there before
// stays until this run first replaces one of its files (RemoveOldSummary).
fs::path PrepareRunFolder(const fs::path& dir) {
  CheckRunOutputFolder(dir);
  RemoveStaleTemporaries(dir);
  return dir;
}
}  // namespace

namespace {
std::vector<Eigen::Vector2d> Xy(const std::vector<StampedPose>& poses) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : poses) out.emplace_back(p.x, p.y);
  return out;
}
}  // namespace

MapOutput::MapOutput(const fs::path& dir, Json parameters)
    : dir_(PrepareRunFolder(dir)),
      staged_(std::make_unique<StagedOutputs>(dir)),
      parameters_(std::move(parameters)),
      frames_(dir / "frames.jsonl"),
      trajectory_(dir / "trajectory.csv") {}

MapOutput::~MapOutput() = default;

void MapOutput::RemoveOldSummary() const {
  if (replacing_) return;
  std::error_code ec;
  fs::remove(dir_ / "summary.json", ec);
  replacing_ = true;
}

void MapOutput::Add(const FrameRecord& f, const FrameResult& r) {
  frames_.Add(f.index, f.timestamp, r);
  trajectory_.Add(f.index, f.timestamp, r, f.odometry, f.groundtruth);
  online_.push_back({f.timestamp, r.map_pose.x, r.map_pose.y, 0, r.map_pose.yaw});
  const auto stamped = [&](const Eigen::Vector4f& v) { return StampedPose{f.timestamp, v[0], v[1], v[2], v[3]}; };
  if (f.odometry) odometry_poses_.push_back(stamped(*f.odometry));
  if (f.groundtruth) gt_poses_.push_back(stamped(*f.groundtruth));
  experience_of_frame_.push_back(r.experience.experience);
  view_cell_of_frame_.push_back(r.view.cell);
  if (r.view.created && !f.rgb.empty()) thumbnails_[r.view.cell] = ViewerThumbnail(f.rgb);
  offset_of_frame_.push_back(r.offset);
  ms_view_.push_back(r.ms_view);
  ms_pose_.push_back(r.ms_pose_cells);
  ms_map_.push_back(r.ms_experience);
  ms_total_.push_back(r.ms_total);
  if (r.experience.loop_closure) loop_frames_.push_back(online_.size() - 1);
  if (r.odometry.reset) reset_frames_.push_back(online_.size() - 1);
  loop_closures_ += r.experience.loop_closure;
  bridged_ += r.odometry.bridged;
  resets_ += r.odometry.reset;
  without_view_ += r.view.cell < 0;
}

SaveSchedule SaveSchedule::Parse(const std::string& text) {
  SaveSchedule s;
  if (text.empty() || text == "0" || text == "0s") return s;
  const bool in_seconds = text.back() == 's';
  const std::string number = in_seconds ? text.substr(0, text.size() - 1) : text;
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != number.size() || !(v > 0) || v > 1e9 || (!in_seconds && v != std::floor(v))) {
    throw ConfigError("--save-every: '" + text + "' is not a number of frames (e.g. 100) or of seconds (e.g. 30s)");
  }
  if (in_seconds) {
    s.seconds = v;
  } else {
    s.frames = static_cast<int64_t>(v);
  }
  return s;
}

bool SaveSchedule::Due(int64_t frames_done, double now_s) {
  if (last_s_ < 0) last_s_ = now_s;
  const bool due = (frames > 0 && frames_done - last_frames_ >= frames) || (seconds > 0 && now_s - last_s_ >= seconds);
  if (due) {
    last_frames_ = frames_done;
    last_s_ = now_s;
  }
  return due;
}

void MapOutput::SaveMap(const SlamRuntime& rt) const {
  RemoveOldSummary();  // the folder no longer holds the run before
  WriteMapFile(dir_ / "map.json", rt.Snapshot(), parameters_);
}

Json MapOutput::Finish(const SlamRuntime& rt, const Json& extra_summary) {
  // Every output is staged first, then committed at once: a failure or a second signal before the
  // commit leaves the folder as it was (util/stop_signal.h, io/run_manifest.h).
  const SecondStopDeferral deferral;
  StagedOutputs& staged = *staged_;
  const ExperienceMap& em = rt.experience_map();
  const ViewCells& vc = rt.view_cells();
  WriteMapFile(staged.Stage("map.json"), rt.Snapshot(), parameters_);
  staged.Write("config.json", parameters_.dump(2) + "\n");  // as config::WriteResolved writes it
  staged.ExitIfStoppedTwice();

  Json summary = SummaryCounts(em, vc.size(), extra_summary);
  // Map error after the best rigid alignment (lslam-eval's default), when ground truth is known,
  // of each frame where the final (relaxed) map puts it (slam/map_track.h).
  const std::vector<Eigen::Vector2d> truth = Xy(gt_poses_), raw = Xy(odometry_poses_);
  const std::vector<Pose2> final_track = FinalMapTrack(em.experiences(), experience_of_frame_, offset_of_frame_);
  const std::vector<Eigen::Vector2d> final_map = Positions(final_track);
  std::vector<StampedPose> final_poses;
  for (size_t i = 0; i < final_track.size(); ++i) {
    final_poses.push_back({online_[i].t, final_track[i].x, final_track[i].y, 0, final_track[i].yaw});
  }
  Similarity2 to_gt;
  const bool aligned = truth.size() == final_map.size() && truth.size() >= 2;
  if (aligned) {
    const TrackAlignment m = AlignTrack(final_map, truth, Alignment::kRigid);
    to_gt = m.transform;
    summary["map_error_m"] = {{"rms", m.error.rms}, {"max", m.error.max}};
    if (raw.size() == truth.size()) {
      const AlignmentError o = AlignTrack(raw, truth, Alignment::kRigid).error;
      summary["odometry_error_m"] = {{"rms", o.rms}, {"max", o.max}};
    }
  }
  WriteMapFigure(FigureData(em, vc.size(), aligned ? &to_gt : nullptr, truth, raw), staged.Stage("map.png"));
  staged.Write("map.html", MapViewerPage(ViewerData(em, vc.size(), aligned ? &to_gt : nullptr, final_map, truth, raw)));
  staged.ExitIfStoppedTwice();
  // The standard formats (io/trajectory_export.h): the estimate as it was at each frame
  // (online), each frame where the final map puts it (what lslam-eval scores), the raw odometry
  // and the ground truth where every frame has them, and the map graph.
  std::vector<std::string> files = {"config.json",  "map.json",       "map.png", "map.html",
                                    "frames.jsonl", "trajectory.csv", "map.g2o"};
  const auto both = [&](const std::string& name, const std::vector<StampedPose>& poses) {
    WriteTum(staged.Stage(name + ".tum"), poses);
    WriteKitti(staged.Stage(name + ".kitti"), poses);
    files.push_back(name + ".tum");
    files.push_back(name + ".kitti");
    staged.ExitIfStoppedTwice();
  };
  both("trajectory_online", online_);
  both("trajectory_map", final_poses);
  if (odometry_poses_.size() == online_.size()) both("odometry", odometry_poses_);
  if (gt_poses_.size() == online_.size()) both("groundtruth", gt_poses_);
  WriteG2o(staged.Stage("map.g2o"), em);
  staged.ExitIfStoppedTwice();

  // The commit: the run before goes, every staged file and the streamed ones are renamed into
  // place, and summary.json comes last, listing the files it belongs with (io/run_manifest.h).
  // A second signal from here on is taken when it is done (the deferral). An output that would
  // land on a folder is refused first, while the run before is still whole.
  staged.CheckTargets({"frames.jsonl", "trajectory.csv"});
  RemoveOldSummary();
  frames_.Commit();
  trajectory_.Commit();
  staged.Commit();
  summary["files"] = RunManifest(dir_, files);
  WriteFileAtomically(dir_ / "summary.json", summary.dump(2) + "\n");
  return summary;
}

Json MapOutput::SummaryCounts(const ExperienceMap& em, size_t view_cells, const Json& extra) const {
  Json summary = extra;
  summary["frames"] = online_.size();
  summary["frames_without_view"] = without_view_;  // view_cell -1 in frames.jsonl (the uncertainty limit)
  summary["view_cells"] = view_cells;
  summary["experiences"] = em.experiences().size();
  summary["links"] = em.links().size();
  summary["loop_closures"] = loop_closures_;
  summary["odometry_bridged_frames"] = bridged_;
  summary["odometry_resets"] = resets_;
  summary["latency_ms"] = {{"view_cells", Percentiles(ms_view_)},
                           {"pose_cells", Percentiles(ms_pose_)},
                           {"experience_map", Percentiles(ms_map_)},
                           {"total", Percentiles(ms_total_)}};
  return summary;
}

MapViewerData MapOutput::ViewerData(const ExperienceMap& em, size_t view_cells, const Similarity2* to_gt,
                                    const std::vector<Eigen::Vector2d>& final_map,
                                    const std::vector<Eigen::Vector2d>& truth,
                                    const std::vector<Eigen::Vector2d>& raw) const {
  const auto placed = [&](const Eigen::Vector2d& p) { return to_gt ? to_gt->Apply(p) : p; };
  MapViewerData d;
  d.title = to_gt ? "experience map (aligned to ground truth)" : "experience map";
  d.note = std::to_string(em.experiences().size()) + " experiences, " + std::to_string(loop_closures_) +
           " loop closures, " + std::to_string(view_cells) + " view cells, " + std::to_string(online_.size()) +
           " frames";
  for (const Experience& e : em.experiences()) {
    d.experiences.push_back(placed({e.pose.x, e.pose.y}));
    d.experience_view_cell.push_back(e.view_cell);
  }
  for (const ExperienceLink& l : em.links()) {
    d.links.emplace_back(l.from, l.to);
    d.link_is_closure.push_back(l.loop_closure);
  }
  for (const auto& p : final_map) d.platform.push_back(placed(p));
  if (!truth.empty()) d.tracks.push_back({"ground truth", "#2e7d32", true, truth, {}});
  // Raw odometry is in its own frame and jumps back at each reset: off unless it is all there is.
  if (!raw.empty()) d.tracks.push_back({"raw odometry (own frame)", "#c62828", truth.empty(), raw, reset_frames_});
  d.frame_experience = experience_of_frame_;
  d.frame_view_cell = view_cell_of_frame_;
  d.closure_frames = loop_frames_;
  d.thumbnails = thumbnails_;
  return d;
}

MapFigure MapOutput::FigureData(const ExperienceMap& em, size_t view_cells, const Similarity2* to_gt,
                                const std::vector<Eigen::Vector2d>& truth,
                                const std::vector<Eigen::Vector2d>& raw) const {
  MapFigure f;
  f.note = std::to_string(em.experiences().size()) + " experiences, " + std::to_string(em.links().size()) + " links, " +
           std::to_string(loop_closures_) + " loop closures, " + std::to_string(resets_) + " odometry resets, " +
           std::to_string(view_cells) + " view cells";
  f.truth = truth;
  f.raw = raw;
  for (const Experience& e : em.experiences()) {
    f.experiences.push_back(to_gt ? to_gt->Apply({e.pose.x, e.pose.y}) : Eigen::Vector2d(e.pose.x, e.pose.y));
  }
  f.aligned = to_gt != nullptr;
  for (const ExperienceLink& l : em.links()) f.links.emplace_back(l.from, l.to);
  f.experience_of_frame = experience_of_frame_;
  f.loop_frames = loop_frames_;
  f.reset_frames = reset_frames_;
  return f;
}

}  // namespace lslam
