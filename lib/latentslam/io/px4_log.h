// A PX4 flight controller's log (a ULog, io/ulog.h) as timed tracks: the EKF's position and
// heading as odometry, the logged commands as actions, and the EKF's position resets.
#pragma once

#include <string>

#include "latentslam/io/timed_tracks.h"
#include "latentslam/io/ulog.h"

namespace lslam {

// Which logged commands become the flight's actions; each kind has its own action names, so a
// model is never fed commands of another meaning than it was trained on.
//  - actuator_controls: actuator_controls_0 control[2], [1], [0], [3], PX4's normalised
//    commands, named yaw, pitch, roll, thrust (the synthetic flights' and the shipped model's);
//  - attitude_setpoint: vehicle_attitude_setpoint yaw/pitch/roll_body (rad) and thrust,
//    named yaw_sp, pitch_sp, roll_sp, thrust_sp;
//  - rates_setpoint: vehicle_rates_setpoint yaw/pitch/roll (rad/s) and thrust, named
//    yaw_rate_sp, pitch_rate_sp, roll_rate_sp, thrust_sp.
// "auto" takes the first of these the log holds.
inline constexpr const char* kPx4ActionSources[] = {"actuator_controls", "attitude_setpoint", "rates_setpoint"};

// Odometry from vehicle_local_position (x, y, z and heading, or yaw in older logs), converted
// from PX4's NED frame to the flights' z-up frame: x east, y north, z up, yaw from east towards
// north. Times are seconds since the first vehicle_local_position sample. A change of
// xy_reset_counter marks a reset. Throws DataError naming the file and topic when the log has no
// local position or none of the requested commands (listing the topics it has).
TimedTracks ReadPx4Tracks(const ULogFile& log, const std::string& actions = "auto");

}  // namespace lslam
