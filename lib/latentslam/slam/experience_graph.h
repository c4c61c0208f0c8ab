// The experience map's graph: experiences (a pose-cell position and a view cell, placed at a map
// pose) and the links between them that carry odometry. What the map builds (experience_map.h),
// the closure gate checks candidates against (closure_gate.h) and the back ends move
// (pose_graph.h, robust_pose_graph.h).
#pragma once

#include <cmath>

#include "latentslam/slam/motion.h"
#include "latentslam/slam/pose_cell_position.h"

namespace lslam {

struct Experience {
  PoseCellPosition pose_cells;  // where the pose-cell peak was when it was made
  int view_cell = -1;           // -1: made on a frame without a view (no view recalls it)
  Pose2 pose;                   // map pose, moved by relaxation
  // Intrusive lists (indices, -1 ends): links out of / into this experience, and the next
  // experience of the same view cell.
  int first_link_out = -1;
  int first_link_in = -1;
  int next_of_view = -1;
};

// Odometry from one experience to another, in the frame of `from` (OpenRatSLAM's d, heading,
// facing): `to` lies `distance_m` away in direction `heading_rad` and faces `facing_rad`.
struct ExperienceLink {
  int from = -1;
  int to = -1;
  double distance_m = 0;
  double heading_rad = 0;
  double facing_rad = 0;
  bool loop_closure = false;  // made by a loop closure, not by flying from `from` to `to`
  int next_out = -1;          // next link out of `from`
  int next_in = -1;           // next link into `to`
};

// The link's odometry as a motion in the frame of `from` (forward, left, turn).
inline Motion LinkStep(const ExperienceLink& l) {
  return {l.distance_m * std::cos(l.heading_rad), l.distance_m * std::sin(l.heading_rad), l.facing_rad};
}

}  // namespace lslam
