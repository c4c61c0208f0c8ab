#include "latentslam/slam/action_motion_model.h"

namespace lslam {

ActionMotionModel::ActionMotionModel(int actions, double forgetting)
    : n_(actions + 1),
      forgetting_(forgetting),
      p_(Eigen::MatrixXd::Identity(n_, n_) * 1e3),
      weights_(Eigen::MatrixXd::Zero(n_, 3)) {}

Eigen::VectorXd ActionMotionModel::Features(const float* action) const {
  Eigen::VectorXd x(n_);
  x[0] = 1.0;
  for (int i = 1; i < n_; ++i) x[i] = action != nullptr ? double(action[i - 1]) : 0.0;
  return x;
}

void ActionMotionModel::Learn(const float* action, const Motion& observed) {
  const Eigen::VectorXd x = Features(action);
  const Eigen::VectorXd px = p_ * x;
  const Eigen::VectorXd gain = px / (forgetting_ + x.dot(px));
  const Eigen::RowVector3d y(observed.forward_m, observed.left_m, observed.yaw_rad);
  weights_ += gain * (y - x.transpose() * weights_);
  p_ = (p_ - gain * px.transpose()) / forgetting_;
  ++learned_;
}

Motion ActionMotionModel::Predict(const float* action) const {
  if (learned_ < 2 * n_) return {};  // too little seen yet: predict no motion
  const Eigen::RowVector3d y = Features(action).transpose() * weights_;
  return {y[0], y[1], y[2]};
}

}  // namespace lslam
