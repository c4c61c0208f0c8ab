#include "latentslam/io/px4_log.h"

#include <fmt/format.h>

#include <cmath>

#include "latentslam/util/errors.h"

namespace lslam {

namespace {

constexpr const char* kPosition = "vehicle_local_position";

[[noreturn]] void Bad(const ULogFile& log, const std::string& problem) {
  std::string topics;
  for (const auto& t : log.topics()) topics += (topics.empty() ? "" : ", ") + t;
  throw DataError(log.path().string() + ": " + problem + " (its topics: " + topics + ")");
}

double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

// The actions of one kind, or false when the log lacks its topic.
bool ReadActions(const ULogFile& log, const std::string& kind, TimedTracks& out, uint64_t t0_us) {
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
  out.action_names = names;
  out.actions.values.resize(long(s.timestamp_us.size()), 4);
  for (size_t i = 0; i < s.timestamp_us.size(); ++i) {
    out.actions.t.push_back((double(s.timestamp_us[i]) - double(t0_us)) * 1e-6);
    for (int c = 0; c < 4; ++c) out.actions.values(long(i), c) = float(scale[size_t(c)] * s.columns[size_t(c)][i]);
  }
  out.source += ", " + topic;
  return true;
}

}  // namespace

TimedTracks ReadPx4Tracks(const ULogFile& log, const std::string& actions) {
  if (!log.has(kPosition)) Bad(log, std::string("no ") + kPosition + " (the EKF's position) in the log");
  const std::string heading = log.has_field(kPosition, "heading") ? "heading" : "yaw";
  const ULogFile::Series p = log.Read(kPosition, {"x", "y", "z", heading, "xy_reset_counter"});
  TimedTracks out;
  out.source = log.path().string() + " (" + kPosition;
  const uint64_t t0 = p.timestamp_us.front();
  out.odometry.values.resize(long(p.timestamp_us.size()), 4);
  for (size_t i = 0; i < p.timestamp_us.size(); ++i) {
    const double t = (double(p.timestamp_us[i]) - double(t0)) * 1e-6;
    if (i > 0 && t <= out.odometry.t.back()) {
      throw DataError(fmt::format("{}: {}: timestamps do not increase at message {} ({} us after {} us)",
                                  log.path().string(), kPosition, i, p.timestamp_us[i], p.timestamp_us[i - 1]));
    }
    out.odometry.t.push_back(t);
    // NED (x north, y east, z down, heading clockwise from north) to x east, y north, z up.
    out.odometry.values.row(long(i)) << float(p.columns[1][i]), float(p.columns[0][i]), float(-p.columns[2][i]),
        float(WrapAngle(M_PI / 2 - p.columns[3][i]));
    if (i > 0 && p.columns[4][i] != p.columns[4][i - 1]) out.odometry_resets.push_back(t);
  }
  bool found = false;
  if (actions == "auto") {
    for (const char* kind : kPx4ActionSources) {
      if ((found = ReadActions(log, kind, out, t0))) break;
    }
  } else if (std::find(std::begin(kPx4ActionSources), std::end(kPx4ActionSources), actions) !=
             std::end(kPx4ActionSources)) {
    found = ReadActions(log, actions, out, t0);
  } else {
    throw ConfigError("--actions: '" + actions + "' is not one of auto, actuator_controls, attitude_setpoint, rates_setpoint");
  }
  if (!found) Bad(log, "no logged commands of the kind asked for (--actions " + actions + ")");
  out.source += ")";
  return out;
}

}  // namespace lslam
