// A PX4 flight controller's log (a ULog, import/ulog.h) as timed tracks: the EKF's position and
// heading as odometry, the logged commands as actions, the EKF's position resets, and a
// simulator's true position as ground truth.
#pragma once

#include <string>

#include "latentslam/import/timed_tracks.h"
#include "latentslam/import/ulog.h"

namespace lslam {

// Which logged commands become the flight's actions; each kind has its own action names, so a
// model is never fed commands of another meaning than it was trained on.
//  - actuator_controls: actuator_controls_0 control[2], [1], [0], [3], PX4's normalised
//    commands, named yaw, pitch, roll, thrust (the synthetic flights' and the shipped model's);
//  - torque_thrust_setpoint: the same commands as newer PX4 logs them (actuator_controls_0 is
//    gone from v1.14): vehicle_torque_setpoint xyz[2], [1], [0] (yaw, pitch, roll torque,
//    normalised) and -vehicle_thrust_setpoint xyz[2] (the body z axis points down, so upward
//    thrust is negative), at the messages of either topic, holding the other's latest; also
//    named yaw, pitch, roll, thrust. A NaN (PX4: "the motors affecting this axis are stopped")
//    becomes 0, as PX4 itself wrote it into actuator_controls_0;
//  - attitude_setpoint: vehicle_attitude_setpoint yaw/pitch/roll_body (rad) and thrust,
//    named yaw_sp, pitch_sp, roll_sp, thrust_sp;
//  - rates_setpoint: vehicle_rates_setpoint yaw/pitch/roll (rad/s) and thrust, named
//    yaw_rate_sp, pitch_rate_sp, roll_rate_sp, thrust_sp.
// "auto" takes the first of these the log holds; "none" reads no commands (the flight gets the
// one `none` column of zeros, as a dataset without commands).
inline constexpr const char* kPx4ActionSources[] = {"actuator_controls", "torque_thrust_setpoint", "attitude_setpoint",
                                                    "rates_setpoint"};

// Odometry from vehicle_local_position (x, y, z and heading, or yaw in older logs), converted
// from PX4's NED frame to the flights' z-up frame: x east, y north, z up, yaw from east towards
// north. Times are seconds since the first vehicle_local_position sample. A change of
// xy_reset_counter marks a reset. Where the log has vehicle_local_position_groundtruth (a
// simulator's true state, in the same message format), it becomes the ground truth (x, y, z, yaw),
// converted the same way and on the same clock. Throws DataError naming the file and topic when
// the log has no local position or none of the requested commands (listing the topics it has),
// ConfigError for an unknown `actions`.
TimedTracks ReadPx4Tracks(const ULogFile& log, const std::string& actions = "auto");

}  // namespace lslam
