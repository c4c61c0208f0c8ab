#include "latentslam/synth/flight_model.h"

#include <algorithm>
#include <cmath>

namespace lslam::synth {
namespace {

constexpr double kGravity = 9.81;
constexpr int kSubsteps = 5;
constexpr float kAttitudeLag = 0.12f;  // s, first-order response of pitch and roll
constexpr float kYawLag = 0.10f;       // s
constexpr float kPi = 3.14159265358979f;

float Wrap(float a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

FlightModel::FlightModel(const RouteOptions& route, uint64_t seed) : route_(route) {
  for (const auto& w : route_.waypoints) points_.emplace_back(float(w[0]), float(w[1]));
  Random rng(seed ^ 0x5eed0f11e5ull);
  phase_[0] = rng.Uniform(0, 6.283185307179586);
  phase_[1] = rng.Uniform(0, 6.283185307179586);
  state_.position << points_[0].x(), points_[0].y(), DesiredHeight(0);
  const Eigen::Vector2f d = points_[1] - points_[0];
  state_.yaw = std::atan2(d.y(), d.x());
}

float FlightModel::DesiredHeight(double t) const {
  const double mid = 0.5 * (route_.height_min + route_.height_max);
  const double amp = 0.5 * (route_.height_max - route_.height_min);
  const double w = 2 * M_PI / route_.height_period_s;
  return float(mid + amp * (0.6 * std::sin(w * t + phase_[0]) + 0.4 * std::sin(w * t / 0.37 + phase_[1])));
}

DroneCommand FlightModel::Control(double t) const {
  const DroneState& s = state_;
  const float max_tilt = float(route_.max_tilt_deg * M_PI / 180.0);
  const Eigen::Vector2f pos = s.position.head<2>();
  const Eigen::Vector2f d = points_[target_] - pos;
  const float dist = d.norm();
  const float heading_error = Wrap(std::atan2(d.y(), d.x()) - s.yaw);

  DroneCommand c;
  const float yaw_rate = std::clamp(1.5f * heading_error, -float(route_.max_yaw_rate), float(route_.max_yaw_rate));
  c.yaw = yaw_rate / float(route_.max_yaw_rate);

  // Fly towards the waypoint, slowing to turn on the spot when facing away from it (the yaw
  // turns at aisle ends) and when close.
  const float align = std::max(0.0f, std::cos(heading_error));
  const float speed = float(route_.speed) * align * align * std::min(1.0f, 0.35f + dist / 1.5f);
  const Eigen::Vector2f v_des = dist > 1e-4f ? Eigen::Vector2f(d / dist * speed) : Eigen::Vector2f::Zero();
  Eigen::Vector2f a = 1.2f * (v_des - s.velocity.head<2>());
  if (a.norm() > 1.5f) a *= 1.5f / a.norm();
  const float cy = std::cos(s.yaw), sy = std::sin(s.yaw);
  const float a_fwd = a.x() * cy + a.y() * sy;
  const float a_left = -a.x() * sy + a.y() * cy;
  const float pitch = std::clamp(-std::atan(a_fwd / float(kGravity)), -max_tilt, max_tilt);
  const float roll = std::clamp(-std::atan(a_left / float(kGravity)), -max_tilt, max_tilt);
  c.pitch = pitch / max_tilt;
  c.roll = roll / max_tilt;

  const float az = 2.0f * (DesiredHeight(t) - s.position.z()) - 1.8f * s.velocity.z();
  c.thrust = std::clamp(0.5f * (1.0f + az / float(kGravity)), 0.0f, 1.0f);
  return c;
}

DroneCommand FlightModel::Step(double dt) {
  const float max_tilt = float(route_.max_tilt_deg * M_PI / 180.0);
  const float h = float(dt / kSubsteps);
  DroneCommand first;
  for (int k = 0; k < kSubsteps; ++k) {
    const DroneCommand c = Control(time_);
    if (k == 0) first = c;
    DroneState& s = state_;
    s.pitch += (c.pitch * max_tilt - s.pitch) * h / kAttitudeLag;
    s.roll += (c.roll * max_tilt - s.roll) * h / kAttitudeLag;
    s.yaw_rate += (c.yaw * float(route_.max_yaw_rate) - s.yaw_rate) * h / kYawLag;
    s.yaw = Wrap(s.yaw + s.yaw_rate * h);
    const float a_fwd = -float(kGravity) * std::tan(s.pitch);
    const float a_left = -float(kGravity) * std::tan(s.roll);
    const float cy = std::cos(s.yaw), sy = std::sin(s.yaw);
    Eigen::Vector3f a(a_fwd * cy - a_left * sy, a_fwd * sy + a_left * cy, float(kGravity) * (2.0f * c.thrust - 1.0f));
    a -= 0.3f * s.velocity;  // air drag
    s.velocity += a * h;
    s.position += s.velocity * h;
    time_ += h;

    if ((points_[target_] - s.position.head<2>()).norm() < float(route_.waypoint_radius)) {
      const bool last = target_ + 1 == points_.size();
      if (!last || route_.loop) {
        ++reached_;
        target_ = last ? 0 : target_ + 1;
      }
    }
  }
  return first;
}

}  // namespace lslam::synth
