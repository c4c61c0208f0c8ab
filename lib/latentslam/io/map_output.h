// What lslam-run writes into --out DIR, every file atomically (written under a temporary name,
// renamed when complete): map.json (experiences, links, view cells with their descriptors, the
// parameters used), config.json (those parameters), trajectory.csv and frames.jsonl (one row per
// frame, streamed to temporary files during the run), map.png (ground truth, raw odometry and
// the experience map side by side, like the drone paper's Figure 2), map.html (the same,
// interactive: io/map_viewer.h), the trajectories in TUM and
// KITTI form and the map as g2o (io/trajectory_export.h), and last summary.json (counts,
// per-stage latency, and the checksums of the other files: io/run_manifest.h).
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "latentslam/io/frame_log.h"
#include "latentslam/io/map_figure.h"
#include "latentslam/io/map_viewer.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/io/trajectory_export.h"
#include "latentslam/io/trajectory_file.h"
#include "latentslam/slam/slam_runtime.h"
#include "latentslam/util/alignment.h"

namespace lslam {

struct FrameRecord {
  int64_t index = 0;
  double timestamp = 0;
  std::optional<Eigen::Vector4f> odometry;     // raw x, y, z, yaw
  std::optional<Eigen::Vector4f> groundtruth;  // x, y, z, yaw
  cv::Mat rgb;                                 // the frame (may be empty): map.html's thumbnail of each new view cell
};

// When --save-every saves the map while running: every `frames` frames, or every `seconds`.
struct SaveSchedule {
  int64_t frames = 0;
  double seconds = 0;
  // "N" (frames) or "Ns" (seconds); "0", "0s" or "" never saves. Throws ConfigError naming --save-every.
  static SaveSchedule Parse(const std::string& text);
  // Whether a save is due after `frames_done` frames at `now_s` (seconds on a steady clock);
  // when it is, the next one is counted from here.
  bool Due(int64_t frames_done, double now_s);

 private:
  int64_t last_frames_ = 0;
  double last_s_ = -1;
};

// Throws ConfigError naming --out when `dir` exists and is not an lslam-run output folder: it
// holds a file lslam-run does not write, or neither an lslam-run summary.json (one with "files")
// nor a map.json; a run there would replace the user's files. A new or empty folder passes.
void CheckRunOutputFolder(const std::filesystem::path& dir);

class MapOutput {
 public:
  // Checks `dir` (CheckRunOutputFolder), creates it, removes the temporaries and staging folders
  // killed runs left, and starts the streamed files. `parameters` is the resolved run config. The
  // summary.json of a run there before stays until this run replaces one of its files (the first
  // SaveMap, or Finish), so a run refused before then leaves a finished run as it was.
  MapOutput(const std::filesystem::path& dir, nlohmann::json parameters);
  // Without Finish() the streamed files' temporary files are removed, and so is `dir` when this
  // created it and nothing was saved into it.
  ~MapOutput();
  MapOutput(const MapOutput&) = delete;
  MapOutput& operator=(const MapOutput&) = delete;

  void Add(const FrameRecord& frame, const FrameResult& result);
  // Writes map.json now, atomically, from the runtime as it stands (--save-every): a run killed
  // later still leaves the map of this frame, which --load-map continues from.
  void SaveMap(const SlamRuntime& runtime) const;
  // Writes map.json, config.json, map.png and the standard formats into a staging folder, then
  // commits: refuses an output that would land on a folder (throwing, the run before left whole),
  // removes the summary.json of the run before, renames the streamed and staged files into place,
  // and writes summary.json last. A second signal while staging exits (128 + it)
  // leaving the folder as it was (the last periodic map.json); one during the commit is taken
  // after it.
  // `extra_summary` is merged into summary.json (e.g. the source and the model).
  nlohmann::json Finish(const SlamRuntime& runtime, const nlohmann::json& extra_summary);

 private:
  // map.png's content (io/map_figure.h); `to_gt` (may be null) aligns the experience map to the
  // ground truth; `truth` and `raw` are the ground-truth and odometry tracks (x, y).
  MapFigure FigureData(const ExperienceMap& map, size_t view_cells, const Similarity2* to_gt,
                       const std::vector<Eigen::Vector2d>& truth, const std::vector<Eigen::Vector2d>& raw) const;
  // summary.json's counts and per-stage latency, over `extra`.
  nlohmann::json SummaryCounts(const ExperienceMap& map, size_t view_cells, const nlohmann::json& extra) const;
  // map.html's data: the map and the per-frame platform (`final_map`), aligned by `to_gt` when
  // it is not null, over the tracks.
  MapViewerData ViewerData(const ExperienceMap& map, size_t view_cells, const Similarity2* to_gt,
                           const std::vector<Eigen::Vector2d>& final_map, const std::vector<Eigen::Vector2d>& truth,
                           const std::vector<Eigen::Vector2d>& raw) const;
  // Removes the summary.json of the run before, once (the folder stops holding that run).
  void RemoveOldSummary() const;

  std::filesystem::path dir_;
  // Declared before the streamed files: destroyed after them, it removes a folder it created and
  // they left empty.
  std::unique_ptr<StagedOutputs> staged_;
  mutable bool replacing_ = false;
  nlohmann::json parameters_;
  FrameLogWriter frames_;
  TrajectoryWriter trajectory_;
  // For the figure and the summary: a few numbers per frame.
  // Per frame: the online map pose, and the raw odometry and ground truth where known.
  std::vector<StampedPose> online_, odometry_poses_, gt_poses_;
  std::vector<int> experience_of_frame_, view_cell_of_frame_;
  std::map<int, std::string> thumbnails_;           // view cell -> JPEG of the frame that made it
  std::vector<Pose2> offset_of_frame_;              // odometry since the experience, for the final map pose
  std::vector<size_t> loop_frames_, reset_frames_;  // frames that closed a loop / reset the odometry
  std::vector<double> ms_view_, ms_pose_, ms_map_, ms_total_;
  int loop_closures_ = 0, bridged_ = 0, resets_ = 0;
  int without_view_ = 0;  // frames that were no view (ViewCellMatch::cell -1: the uncertainty limit)
};

}  // namespace lslam
