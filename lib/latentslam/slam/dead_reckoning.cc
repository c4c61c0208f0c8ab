#include "latentslam/slam/dead_reckoning.h"

namespace lslam {

DeadReckoning::DeadReckoning(const OdometryOptions& options)
    : bridge_actions_(options.bridge == OdometryBridge::kActions), filter_(options) {}

OdometryStep DeadReckoning::Step(const Pose2& estimate, const float* prev_action, int action_size) {
  const bool use_actions = bridge_actions_ && prev_action != nullptr;
  if (use_actions && !action_motion_) action_motion_.emplace(action_size);
  const Motion predicted = use_actions ? action_motion_->Predict(prev_action) : Motion{};
  const OdometryStep step = filter_.Step(estimate, predicted);
  if (use_actions && !step.bridged) action_motion_->Learn(prev_action, step.motion);
  pose_ = Apply(pose_, step.motion);
  return step;
}

}  // namespace lslam
