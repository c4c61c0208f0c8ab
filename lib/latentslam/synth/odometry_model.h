// Imitates the flight controller's EKF pose estimate: body velocity (optical flow) with scale
// error, bias and noise, integrated with a drifting yaw, and tracking-loss events where the
// estimate jumps back to the origin and carries on from there (the drone paper's Figure 2b).
#pragma once

#include <Eigen/Core>

#include "latentslam/synth/flight_model.h"
#include "latentslam/util/config.h"
#include "latentslam/util/random.h"

namespace lslam::synth {

struct OdometryModelOptions {
  double velocity_noise = 0.08;    // m/s, white noise on the measured body velocity
  double velocity_scale = 0.04;    // std of the per-flight scale error of the flow sensor
  double velocity_bias = 0.02;     // m/s, std of the per-flight body-velocity bias
  double yaw_noise = 0.01;         // rad/s, white noise on the yaw rate
  double yaw_drift = 0.0015;       // rad/s, std of the per-flight gyro bias
  double height_noise = 0.03;      // m, noise of the height sensor
  double resets_per_minute = 1.5;  // tracking-loss events
  double min_reset_gap_s = 20;     // no two resets closer than this
  bool reset_yaw = false;          // a reset also zeroes the yaw estimate
};

template <class V>
void VisitFields(V& v, OdometryModelOptions& o) {
  v("velocity_noise", o.velocity_noise, config::Between(0, 10));
  v("velocity_scale", o.velocity_scale, config::Between(0, 0.5));
  v("velocity_bias", o.velocity_bias, config::Between(0, 10));
  v("yaw_noise", o.yaw_noise, config::Between(0, 10));
  v("yaw_drift", o.yaw_drift, config::Between(0, 10));
  v("height_noise", o.height_noise, config::Between(0, 10));
  v("resets_per_minute", o.resets_per_minute, config::Between(0, 600));
  v("min_reset_gap_s", o.min_reset_gap_s, config::Between(0, 1e6));
  v("reset_yaw", o.reset_yaw);
}

class OdometryModel {
 public:
  // The estimate starts at the origin (x = y = 0) with the true yaw and height of `start`.
  OdometryModel(const OdometryModelOptions& options, const DroneState& start, uint64_t seed);

  // Moves the estimate from the previous true state to `now`, `dt` seconds later. Returns
  // x, y, z, yaw.
  Eigen::Vector4f Update(const DroneState& now, double dt);
  bool reset_this_frame() const { return reset_; }
  int resets() const { return resets_; }

 private:
  OdometryModelOptions o_;
  Random rng_;
  DroneState last_;
  Eigen::Vector2f xy_ = Eigen::Vector2f::Zero();
  float yaw_ = 0;
  float scale_ = 1, yaw_bias_ = 0;
  Eigen::Vector2f bias_ = Eigen::Vector2f::Zero();
  double since_reset_ = 0;
  bool reset_ = false;
  int resets_ = 0;
};

}  // namespace lslam::synth
