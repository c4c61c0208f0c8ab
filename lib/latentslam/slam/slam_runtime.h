// One frame at a time through RatSLAM with learned (or pixel) view cells: odometry handling ->
// view cells -> pose cells -> experience map. The per-frame call does no I/O.
#pragma once

#include <memory>
#include <optional>

#include "latentslam/slam/dead_reckoning.h"
#include "latentslam/slam/experience_map.h"
#include "latentslam/slam/map_snapshot.h"
#include "latentslam/slam/odometry_filter.h"
#include "latentslam/slam/pose_cells.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/slam/view_cells.h"

namespace lslam {

// What happened at one frame, and how long each stage took.
struct FrameResult {
  ViewCellMatch view;
  ExperienceStep experience;
  OdometryStep odometry;
  PoseCellPosition peak;
  Pose2 map_pose;      // the platform's pose in the map: the current experience's plus the offset
  Pose2 offset;        // the odometry since the current experience, in its frame
  double ms_view = 0;  // descriptor / template + matching
  double ms_pose_cells = 0;
  double ms_experience = 0;
  double ms_total = 0;
};

class SlamRuntime {
 public:
  // `view_cells` is the latent or the template kind (owned).
  SlamRuntime(const SlamConfig& config, std::unique_ptr<ViewCells> view_cells);

  // One frame with the platform's absolute pose estimate (x, y, yaw; may reset), or with the
  // frame's motion when the source gives motion directly (velocity or visual odometry). With
  // odometry.bridge = "actions", frames whose estimate failed get the motion predicted from
  // the frame's command (frame.prev_action), learnt from the good frames.
  FrameResult Step(const FrameView& frame, const Pose2& odometry_estimate);
  FrameResult StepWithMotion(const FrameView& frame, const Motion& motion);

  // Continues from a saved map: its view cells, their places in the pose cells, experiences and
  // links. Call before the first frame. Throws DataError when the map's view-cell kind or
  // descriptor size differ from this runtime's.
  void Restore(const MapSnapshot& map);
  // The map as it stands: view cells, their pose-cell places, experiences and links.
  MapSnapshot Snapshot() const;

  const ViewCells& view_cells() const { return *view_cells_; }
  const PoseCells& pose_cells() const { return pose_cells_; }
  const ExperienceMap& experience_map() const { return map_; }
  const SlamConfig& config() const { return config_; }

 private:
  FrameResult Process(const FrameView& frame, const std::optional<Pose2>& estimate, const Motion& motion);

  SlamConfig config_;
  std::unique_ptr<ViewCells> view_cells_;
  DeadReckoning odometry_;
  PoseCells pose_cells_;
  ExperienceMap map_;
};

}  // namespace lslam
