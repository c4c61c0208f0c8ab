// The drone: a waypoint-following controller and simple multirotor dynamics. It produces the
// exact pose at every frame and the commands (yaw, pitch, roll, thrust) that produced it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "latentslam/util/config.h"
#include "latentslam/util/random.h"

namespace lslam::synth {

struct RouteOptions {
  std::vector<std::vector<double>> waypoints;  // [[x, y], ...] in the hall (m)
  bool loop = true;                            // after the last waypoint, fly back to the first and repeat
  double speed = 0.8;                          // cruise speed (m/s)
  double height_min = 0.8;                     // height varies smoothly within [height_min, height_max] (m)
  double height_max = 1.8;
  double height_period_s = 25;    // the height's slowest oscillation
  double max_yaw_rate = 0.8;      // rad/s
  double max_tilt_deg = 12;       // pitch and roll command limit
  double waypoint_radius = 0.35;  // a waypoint counts as reached within this distance (m)
};

template <class V>
void VisitFields(V& v, RouteOptions& o) {
  v("waypoints", o.waypoints, config::Between(-1000, 1000));
  v("loop", o.loop);
  v("speed", o.speed, config::Between(0.05, 3));
  v("height_min", o.height_min, config::Between(0.2, 100));
  v("height_max", o.height_max, config::Between(0.2, 100));
  v("height_period_s", o.height_period_s, config::Between(1, 1e6));
  v("max_yaw_rate", o.max_yaw_rate, config::Between(0.05, 6));
  v("max_tilt_deg", o.max_tilt_deg, config::Between(1, 45));
  v("waypoint_radius", o.waypoint_radius, config::Between(0.05, 2));
}

// The exact state at one frame.
struct DroneState {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f velocity = Eigen::Vector3f::Zero();  // world frame
  float yaw = 0, pitch = 0, roll = 0;                  // radians; pitch nose-up, roll right-down
  float yaw_rate = 0;
};

// The commands sent at one frame, each normalised: yaw (yaw-rate command / max yaw rate),
// pitch and roll (attitude command / max tilt), all in [-1, 1], thrust in [0, 1] (0.5 hovers).
struct DroneCommand {
  float yaw = 0, pitch = 0, roll = 0, thrust = 0.5f;
};

class FlightModel {
 public:
  // Starts hovering at the first waypoint, facing the second. `seed` varies the height profile.
  FlightModel(const RouteOptions& route, uint64_t seed);

  // Advances by one frame period `dt` (simulated internally in finer steps) and returns the
  // command issued at the start of the frame; state() is then the state at the frame's end.
  DroneCommand Step(double dt);
  const DroneState& state() const { return state_; }
  // Waypoints reached so far (counting repeats).
  int waypoints_reached() const { return reached_; }

 private:
  DroneCommand Control(double t) const;
  float DesiredHeight(double t) const;

  RouteOptions route_;
  std::vector<Eigen::Vector2f> points_;
  DroneState state_;
  size_t target_ = 1;
  int reached_ = 0;
  double time_ = 0;
  double phase_[2] = {0, 0};
};

}  // namespace lslam::synth
