// Each frame where the relaxed experience map finally puts it: the pose of the experience the
// frame was at, composed with the odometry since that experience (FrameResult::offset). One
// definition for lslam-run's trajectory_map.tum and summary.json's map error, and for what
// lslam-eval scores.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "latentslam/slam/experience_graph.h"
#include "latentslam/slam/motion.h"

namespace lslam {

// Frame i was at experience `experience_of_frame[i]` (an index into `experiences`), moved by
// `offset_of_frame[i]` since it. Throws std::out_of_range for an index outside `experiences` and
// std::invalid_argument when the two lists differ in length.
std::vector<Pose2> FinalMapTrack(const std::vector<Experience>& experiences,
                                 const std::vector<int>& experience_of_frame,
                                 const std::vector<Pose2>& offset_of_frame);

// The positions (x, y) of `poses`.
std::vector<Eigen::Vector2d> Positions(const std::vector<Pose2>& poses);

}  // namespace lslam
