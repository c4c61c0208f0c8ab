// Planar poses and per-frame motion, shared by the odometry filter, the pose cells and the
// experience map. Conventions follow the flight format: right-handed, z up, yaw counter-clockwise
// about z from +x, radians.
#pragma once

#include <cmath>

namespace lslam {

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle into [-pi, pi).
inline double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

// A pose in the plane.
struct Pose2 {
  double x = 0;
  double y = 0;
  double yaw = 0;
};

// One frame's motion in the body frame of the pose it starts from: first translate by
// (forward_m, left_m), then turn by yaw_rad.
struct Motion {
  double forward_m = 0;
  double left_m = 0;
  double yaw_rad = 0;
};

// The pose reached from `p` after `m`.
inline Pose2 Apply(const Pose2& p, const Motion& m) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {p.x + c * m.forward_m - s * m.left_m, p.y + s * m.forward_m + c * m.left_m, WrapAngle(p.yaw + m.yaw_rad)};
}

// The motion that takes `from` to `to` (so Apply(from, Between(from, to)) == to).
inline Motion Between(const Pose2& from, const Pose2& to) {
  const double c = std::cos(from.yaw), s = std::sin(from.yaw);
  const double dx = to.x - from.x, dy = to.y - from.y;
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(to.yaw - from.yaw)};
}

// `a` followed by `b`, as one motion.
inline Motion Compose(const Motion& a, const Motion& b) { return Between(Pose2{}, Apply(Apply(Pose2{}, a), b)); }

// The motion that undoes `m`.
inline Motion Inverse(const Motion& m) { return Between(Apply(Pose2{}, m), Pose2{}); }

}  // namespace lslam
