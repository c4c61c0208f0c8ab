#include "latentslam/synth/odometry_model.h"

#include <cmath>

namespace lslam::synth {

OdometryModel::OdometryModel(const OdometryModelOptions& options, const DroneState& start, uint64_t seed)
    : o_(options), rng_(seed ^ 0x0d0e7e1aull), last_(start), yaw_(start.yaw) {
  scale_ = float(1.0 + o_.velocity_scale * rng_.Normal());
  bias_ = Eigen::Vector2f(float(o_.velocity_bias * rng_.Normal()), float(o_.velocity_bias * rng_.Normal()));
  yaw_bias_ = float(o_.yaw_drift * rng_.Normal());
}

Eigen::Vector4f OdometryModel::Update(const DroneState& now, double dt) {
  // What the sensors see: the true motion in the body frame of the previous pose.
  const Eigen::Vector2f d_world = now.position.head<2>() - last_.position.head<2>();
  const float c0 = std::cos(last_.yaw), s0 = std::sin(last_.yaw);
  const Eigen::Vector2f d_body(c0 * d_world.x() + s0 * d_world.y(), -s0 * d_world.x() + c0 * d_world.y());
  float d_yaw = now.yaw - last_.yaw;
  d_yaw = std::atan2(std::sin(d_yaw), std::cos(d_yaw));
  const float fdt = float(dt);
  const float sq = std::sqrt(fdt);

  // What the filter makes of it.
  const Eigen::Vector2f noise(float(o_.velocity_noise * rng_.Normal()), float(o_.velocity_noise * rng_.Normal()));
  const Eigen::Vector2f meas = scale_ * d_body + (bias_ + noise) * fdt;
  const float ce = std::cos(yaw_), se = std::sin(yaw_);
  xy_ += Eigen::Vector2f(ce * meas.x() - se * meas.y(), se * meas.x() + ce * meas.y());
  yaw_ += d_yaw + yaw_bias_ * fdt + float(o_.yaw_noise * rng_.Normal()) * sq;
  yaw_ = std::atan2(std::sin(yaw_), std::cos(yaw_));
  const float z = now.position.z() + float(o_.height_noise * rng_.Normal());

  since_reset_ += dt;
  reset_ = false;
  if (o_.resets_per_minute > 0 && since_reset_ >= o_.min_reset_gap_s && rng_.Chance(o_.resets_per_minute * dt / 60.0)) {
    xy_.setZero();
    if (o_.reset_yaw) yaw_ = 0;
    reset_ = true;
    ++resets_;
    since_reset_ = 0;
  }
  last_ = now;
  return {xy_.x(), xy_.y(), z, yaw_};
}

}  // namespace lslam::synth
