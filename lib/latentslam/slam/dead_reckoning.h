// The platform's odometry as the runtime uses it: each frame's absolute estimate (which may
// reset to the origin or jump) through the OdometryFilter, with failed frames bridged still or
// by the motion predicted from the frame's command (odometry.bridge = "actions", learnt online
// from the good frames), integrated into one continuous pose. SlamRuntime feeds its pose cells
// and experience map from Step's motion; lslam-eval's dead-reckoning baseline is pose() over a
// whole flight with no loop closures.
#pragma once

#include <optional>

#include "latentslam/slam/action_motion_model.h"
#include "latentslam/slam/motion.h"
#include "latentslam/slam/odometry_filter.h"

namespace lslam {

class DeadReckoning {
 public:
  explicit DeadReckoning(const OdometryOptions& options);

  // One frame: its estimate and the command that led to it (a_{t-1}; nullptr when unknown).
  OdometryStep Step(const Pose2& estimate, const float* prev_action, int action_size);
  // The integrated pose, starting at the origin.
  const Pose2& pose() const { return pose_; }

 private:
  bool bridge_actions_;
  OdometryFilter filter_;
  std::optional<ActionMotionModel> action_motion_;
  Pose2 pose_;
};

}  // namespace lslam
