// Motion predicted from the commands, for bridging odometry failures (odometry.bridge =
// "actions"): a linear map from a frame's command a_{t-1} (plus a constant) to that frame's
// body motion (forward, left, yaw), fitted online by recursive least squares with forgetting on
// the frames whose odometry was good. On a drone, pitch drives forward speed, roll sideways
// speed and the yaw command the turn rate, so the map is close to linear.
#pragma once

#include <Eigen/Core>

#include "latentslam/slam/motion.h"

namespace lslam {

class ActionMotionModel {
 public:
  // `actions`: the command size; `forgetting` in (0, 1]: how fast old frames are forgotten.
  explicit ActionMotionModel(int actions, double forgetting = 0.995);

  void Learn(const float* action, const Motion& observed);
  Motion Predict(const float* action) const;
  int frames_learned() const { return learned_; }

 private:
  Eigen::VectorXd Features(const float* action) const;

  int n_;
  double forgetting_;
  Eigen::MatrixXd p_;        // inverse information matrix
  Eigen::MatrixXd weights_;  // features x 3
  int learned_ = 0;
};

}  // namespace lslam
