#include "latentslam/import/px4_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "latentslam/util/errors.h"

namespace lslam {

namespace {

constexpr const char* kPosition = "vehicle_local_position";
constexpr const char* kGroundTruth = "vehicle_local_position_groundtruth";
constexpr const char* kTorque = "vehicle_torque_setpoint";
constexpr const char* kThrust = "vehicle_thrust_setpoint";

[[noreturn]] void Bad(const ULogFile& log, const std::string& problem) {
  std::string topics;
  for (const auto& t : log.topics()) topics += (topics.empty() ? "" : ", ") + t;
  throw DataError(log.path().string() + ": " + problem + " (its topics: " + topics + ")");
}

double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }
double Seconds(uint64_t t_us, uint64_t t0_us) { return (double(t_us) - double(t0_us)) * 1e-6; }

// A topic in vehicle_local_position's format (x, y, z and heading, or yaw in older logs) as x, y,
// z, yaw in the z-up frame, at seconds since t0_us; the times of xy_reset_counter changes to
// `resets` when given.
TimedSeries ReadLocalPosition(const ULogFile& log, const std::string& topic, uint64_t t0_us,
                              std::vector<double>* resets) {
  const std::string heading = log.has_field(topic, "heading") ? "heading" : "yaw";
  std::vector<std::string> fields = {"x", "y", "z", heading};
  if (resets != nullptr) fields.push_back("xy_reset_counter");
  const ULogFile::Series p = log.Read(topic, fields);
  TimedSeries out;
  out.values.resize(long(p.timestamp_us.size()), 4);
  for (size_t i = 0; i < p.timestamp_us.size(); ++i) {
    const double t = Seconds(p.timestamp_us[i], t0_us);
    if (i > 0 && t <= out.t.back()) {
      throw DataError(fmt::format("{}: {}: timestamps do not increase at message {} ({} us after {} us)",
                                  log.path().string(), topic, i, p.timestamp_us[i], p.timestamp_us[i - 1]));
    }
    out.t.push_back(t);
    // NED (x north, y east, z down, heading clockwise from north) to x east, y north, z up.
    out.values.row(long(i)) << float(p.columns[1][i]), float(p.columns[0][i]), float(-p.columns[2][i]),
        float(WrapAngle(M_PI / 2 - p.columns[3][i]));
    if (resets != nullptr && i > 0 && p.columns[4][i] != p.columns[4][i - 1]) resets->push_back(t);
  }
  return out;
}

void SetActions(TimedTracks& out, std::vector<std::string> names, std::vector<double> t,
                const std::vector<std::array<float, 4>>& rows) {
  out.action_names = std::move(names);
  out.actions.t = std::move(t);
  out.actions.values.resize(long(rows.size()), 4);
  for (size_t i = 0; i < rows.size(); ++i) {
    for (int c = 0; c < 4; ++c) out.actions.values(long(i), c) = rows[i][size_t(c)];
  }
}

// vehicle_torque_setpoint and vehicle_thrust_setpoint, two topics at their own times, as one
// series of yaw, pitch, roll, thrust: a row at each message of either once both have been seen,
// holding the other's latest values (one row where both share a timestamp).
bool ReadTorqueThrust(const ULogFile& log, TimedTracks& out, uint64_t t0_us) {
  if (!log.has(kTorque) || !log.has(kThrust)) return false;
  const ULogFile::Series torque = log.Read(kTorque, {"xyz[2]", "xyz[1]", "xyz[0]"});
  const ULogFile::Series thrust = log.Read(kThrust, {"xyz[2]"});
  for (const auto& [topic, s] : {std::pair{kTorque, &torque}, std::pair{kThrust, &thrust}}) {
    for (size_t i = 1; i < s->timestamp_us.size(); ++i) {
      if (s->timestamp_us[i] < s->timestamp_us[i - 1]) {
        throw DataError(fmt::format("{}: {}: timestamps go back at message {} ({} us after {} us)", log.path().string(),
                                    topic, i, s->timestamp_us[i], s->timestamp_us[i - 1]));
      }
    }
  }
  const auto finite = [](double v) { return std::isfinite(v) ? float(v) : 0.0f; };
  std::vector<double> t;
  std::vector<std::array<float, 4>> rows;
  std::array<float, 4> row{};
  bool have_torque = false, have_thrust = false;
  for (size_t i = 0, j = 0; i < torque.timestamp_us.size() || j < thrust.timestamp_us.size();) {
    const bool take_torque = j == thrust.timestamp_us.size() ||
                             (i < torque.timestamp_us.size() && torque.timestamp_us[i] <= thrust.timestamp_us[j]);
    uint64_t at = 0;
    if (take_torque) {
      for (size_t c = 0; c < 3; ++c) row[c] = finite(torque.columns[c][i]);
      at = torque.timestamp_us[i++];
      have_torque = true;
    } else {
      row[3] = -finite(thrust.columns[0][j]);
      at = thrust.timestamp_us[j++];
      have_thrust = true;
    }
    if (!have_torque || !have_thrust) continue;
    const double s = Seconds(at, t0_us);
    if (!t.empty() && t.back() == s) {
      rows.back() = row;
    } else {
      t.push_back(s);
      rows.push_back(row);
    }
  }
  SetActions(out, {"yaw", "pitch", "roll", "thrust"}, std::move(t), rows);
  out.source += std::string(", ") + kTorque + " + " + kThrust;
  return true;
}

// The actions of one kind, or false when the log lacks its topics.
bool ReadActions(const ULogFile& log, const std::string& kind, TimedTracks& out, uint64_t t0_us) {
  if (kind == "torque_thrust_setpoint") return ReadTorqueThrust(log, out, t0_us);
  std::string topic;
  std::vector<std::string> fields, names;
  std::vector<double> scale = {1, 1, 1, 1};
  if (kind == "actuator_controls") {
    topic = "actuator_controls_0";
    fields = {"control[2]", "control[1]", "control[0]", "control[3]"};
    names = {"yaw", "pitch", "roll", "thrust"};
  } else {
    topic = kind == "attitude_setpoint" ? "vehicle_attitude_setpoint" : "vehicle_rates_setpoint";
    fields = kind == "attitude_setpoint" ? std::vector<std::string>{"yaw_body", "pitch_body", "roll_body"}
                                         : std::vector<std::string>{"yaw", "pitch", "roll"};
    // Older logs have a scalar thrust; newer ones a body-frame vector whose -z is the thrust.
    if (log.has_field(topic, "thrust")) {
      fields.push_back("thrust");
    } else {
      fields.push_back("thrust_body[2]");
      scale[3] = -1;
    }
    const std::string suffix = kind == "attitude_setpoint" ? "_sp" : "_rate_sp";
    names = {"yaw" + suffix, "pitch" + suffix, "roll" + suffix, "thrust_sp"};
  }
  if (!log.has(topic)) return false;
  const ULogFile::Series s = log.Read(topic, fields);
  std::vector<double> t;
  std::vector<std::array<float, 4>> rows(s.timestamp_us.size());
  for (size_t i = 0; i < s.timestamp_us.size(); ++i) {
    t.push_back(Seconds(s.timestamp_us[i], t0_us));
    for (size_t c = 0; c < 4; ++c) rows[i][c] = float(scale[c] * s.columns[c][i]);
  }
  SetActions(out, names, std::move(t), rows);
  out.source += ", " + topic;
  return true;
}

}  // namespace

TimedTracks ReadPx4Tracks(const ULogFile& log, const std::string& actions) {
  const bool known =
      actions == "auto" || actions == "none" ||
      std::find(std::begin(kPx4ActionSources), std::end(kPx4ActionSources), actions) != std::end(kPx4ActionSources);
  if (!known) {
    std::string kinds = "auto";
    for (const char* k : kPx4ActionSources) kinds += std::string(", ") + k;
    throw ConfigError("--actions: '" + actions + "' is not one of " + kinds + ", none");
  }
  if (!log.has(kPosition)) Bad(log, std::string("no ") + kPosition + " (the EKF's position) in the log");
  const uint64_t t0 = log.Read(kPosition, {}).timestamp_us.front();
  TimedTracks out;
  out.source = log.path().string() + " (" + kPosition;
  out.odometry = ReadLocalPosition(log, kPosition, t0, &out.odometry_resets);
  bool found = actions == "none";
  if (actions == "auto") {
    for (const char* kind : kPx4ActionSources) {
      if ((found = ReadActions(log, kind, out, t0))) break;
    }
  } else if (!found) {
    found = ReadActions(log, actions, out, t0);
  }
  if (!found) Bad(log, "no logged commands of the kind asked for (--actions " + actions + ")");
  if (log.has(kGroundTruth)) {
    out.groundtruth = ReadLocalPosition(log, kGroundTruth, t0, nullptr);
    out.groundtruth_columns = {"x", "y", "z", "yaw"};
    out.source += std::string(", ") + kGroundTruth;
  }
  out.source += ")";
  return out;
}

}  // namespace lslam
