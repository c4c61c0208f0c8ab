// PX4 logs as tracks, for what the two real sample logs do not hold: the newer command topics
// (vehicle_torque_setpoint + vehicle_thrust_setpoint, which replaced actuator_controls_0 in PX4
// v1.14) and a simulator's vehicle_local_position_groundtruth. The logs are written here, in the
// ULog format, with known values or with the real sample's own numbers (its position and its
// actuator_controls_0 republished as the newer topics, the way PX4's rate controller published
// both); then imported with real frames and run by lslam-run with the shipped model, and a run
// without commands asked for by name (lslam-run --actions none).
#include "latentslam/import/px4_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "flight_fixtures.h"
#include "latentslam/io/flight.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string Real(const std::string& rel) { return testing::RealDataDir() + "/" + rel; }
std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }
fs::path Dir() {
  return testing::TestDir("px4-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
}

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A ULog file as the PX4 logger writes one (version 1, flag bits, formats, subscriptions, data).
class ULogWriter {
 public:
  ULogWriter() {
    bytes_ = std::string("ULog\x01\x12\x35\x01", 8) + Pack(uint64_t{1000});
    Message('B', std::string(40, '\0'));
  }
  // The topic's format, in the logger's "type name;" list (timestamp first), and its subscription.
  uint16_t Add(const std::string& topic, const std::string& fields) {
    Message('F', topic + ":uint64_t timestamp;" + fields);
    const uint16_t id = next_id_++;
    Message('A', std::string(1, '\0') + Pack(id) + topic);
    return id;
  }
  void Data(uint16_t id, uint64_t timestamp_us, const std::string& payload) {
    Message('D', Pack(id) + Pack(timestamp_us) + payload);
  }
  void Save(const fs::path& path) const { std::ofstream(path, std::ios::binary) << bytes_; }

  template <class T>
  static std::string Pack(T v) {
    std::string s(sizeof(T), '\0');
    std::memcpy(s.data(), &v, sizeof(T));
    return s;
  }
  static std::string Floats(const std::vector<float>& v) {
    std::string s;
    for (float f : v) s += Pack(f);
    return s;
  }

 private:
  void Message(char type, const std::string& body) { bytes_ += Pack(uint16_t(body.size())) + type + body; }
  std::string bytes_;
  uint16_t next_id_ = 0;
};

// vehicle_local_position's fields (and vehicle_local_position_groundtruth's: the same message).
constexpr const char* kLocalPosition =
    "float x;float y;float z;float heading;uint8_t xy_reset_counter;uint8_t[3] _padding0;";
// vehicle_torque_setpoint's and vehicle_thrust_setpoint's (PX4's VehicleTorqueSetpoint.msg,
// VehicleThrustSetpoint.msg).
constexpr const char* kVector = "uint64_t timestamp_sample;float[3] xyz;uint8_t[4] _padding0;";

std::string Position(float north, float east, float down, float heading, uint8_t resets = 0) {
  return ULogWriter::Floats({north, east, down, heading}) + ULogWriter::Pack(resets) + std::string(3, '\0');
}
std::string Vector(uint64_t sample, float x, float y, float z) {
  return ULogWriter::Pack(sample) + ULogWriter::Floats({x, y, z}) + std::string(4, '\0');
}

// Known values: the local position at 1.0, 1.1 and 1.2 s, the torque setpoint at 1.0 and 1.05 s,
// the thrust setpoint at 1.02 and 1.05 s (with NaNs, PX4's "motors stopped"), and optionally a
// simulator's ground truth at 1.0 and 1.2 s.
fs::path KnownLog(const fs::path& dir, bool thrust, bool groundtruth) {
  ULogWriter w;
  const uint16_t pos = w.Add("vehicle_local_position", kLocalPosition);
  const uint16_t torque = w.Add("vehicle_torque_setpoint", kVector);
  const uint16_t thr = thrust ? w.Add("vehicle_thrust_setpoint", kVector) : 0;
  const uint16_t gt = groundtruth ? w.Add("vehicle_local_position_groundtruth", kLocalPosition) : 0;
  w.Data(pos, 1000000, Position(1, 2, -0.5f, 0.1f));
  w.Data(torque, 1000000, Vector(999000, 0.1f, 0.2f, 0.3f));
  if (groundtruth) w.Data(gt, 1000000, Position(3, 4, -1, float(M_PI / 2)));
  if (thrust) w.Data(thr, 1020000, Vector(1019000, 0, 0, -0.6f));
  w.Data(torque, 1050000, Vector(1049000, kNaN, -0.25f, 0.35f));
  if (thrust) w.Data(thr, 1050000, Vector(1049000, 0, 0, kNaN));
  w.Data(pos, 1100000, Position(1.5f, 2, -0.5f, 0.2f));
  w.Data(pos, 1200000, Position(2, 2, -0.5f, 0.3f, 1));
  if (groundtruth) w.Data(gt, 1200000, Position(4, 4, -1, float(M_PI)));
  const fs::path path =
      dir / (std::string(thrust ? "torque-thrust" : "torque-only") + (groundtruth ? "-gt" : "") + ".ulg");
  w.Save(path);
  return path;
}

TEST(Px4LogTest, TorqueAndThrustSetpointsAreTheYawPitchRollThrustCommands) {
  const ULogFile log(KnownLog(Dir(), true, false));
  const TimedTracks t = ReadPx4Tracks(log);  // auto: no actuator_controls_0, so the newer topics
  EXPECT_EQ(t.action_names, (std::vector<std::string>{"yaw", "pitch", "roll", "thrust"})) << "the shipped model's";
  EXPECT_NE(t.source.find("vehicle_torque_setpoint + vehicle_thrust_setpoint"), std::string::npos) << t.source;
  // No row before both topics have been seen (the torque at 1.0 s waits for the thrust at
  // 1.02 s); one row where both share a timestamp (1.05 s).
  ASSERT_EQ(t.actions.t.size(), 2u);
  EXPECT_NEAR(t.actions.t[0], 0.02, 1e-9) << "seconds since the first local position";
  EXPECT_NEAR(t.actions.t[1], 0.05, 1e-9);
  EXPECT_FLOAT_EQ(t.actions.values(0, 0), 0.3f) << "yaw = torque xyz[2]";
  EXPECT_FLOAT_EQ(t.actions.values(0, 1), 0.2f) << "pitch = torque xyz[1]";
  EXPECT_FLOAT_EQ(t.actions.values(0, 2), 0.1f) << "roll = torque xyz[0]";
  EXPECT_FLOAT_EQ(t.actions.values(0, 3), 0.6f) << "thrust = -thrust xyz[2] (body z points down)";
  EXPECT_FLOAT_EQ(t.actions.values(1, 0), 0.35f);
  EXPECT_FLOAT_EQ(t.actions.values(1, 1), -0.25f);
  EXPECT_EQ(t.actions.values(1, 2), 0.0f) << "a NaN torque is 0, as PX4 wrote it into actuator_controls_0";
  EXPECT_EQ(t.actions.values(1, 3), 0.0f) << "a NaN thrust (motors stopped) is 0";
  EXPECT_TRUE(t.groundtruth.empty()) << "no vehicle_local_position_groundtruth in this log";
  EXPECT_TRUE(t.groundtruth_columns.empty());
  // Asked for by name, the same; and the older kinds are not in this log.
  EXPECT_EQ(ReadPx4Tracks(log, "torque_thrust_setpoint").actions.values, t.actions.values);
  testing::ExpectOneLineWith(
      testing::ErrorOf<DataError>([&] { ReadPx4Tracks(log, "actuator_controls"); }),
      {log.path().string(), "no logged commands of the kind asked for (--actions actuator_controls)",
       "its topics: vehicle_local_position, vehicle_thrust_setpoint, vehicle_torque_setpoint"});
}

TEST(Px4LogTest, TheTorqueWithoutTheThrustIsNotACommand) {
  const ULogFile log(KnownLog(Dir(), false, false));
  testing::ExpectOneLineWith(
      testing::ErrorOf<DataError>([&] { ReadPx4Tracks(log); }),
      {log.path().string(), "no logged commands of the kind asked for (--actions auto)", "vehicle_torque_setpoint"});
  const TimedTracks none = ReadPx4Tracks(log, "none");
  EXPECT_TRUE(none.action_names.empty()) << "none: no commands (the importer writes the `none` column)";
  EXPECT_TRUE(none.actions.empty());
  EXPECT_EQ(none.odometry.t.size(), 3u);
  testing::ExpectOneLineWith(testing::ErrorOf<ConfigError>([&] { ReadPx4Tracks(log, "joystick"); }),
                             {"--actions: 'joystick' is not one of auto, actuator_controls, torque_thrust_setpoint, "
                              "attitude_setpoint, rates_setpoint, none"});
}

TEST(Px4LogTest, ASimulatorsGroundTruthIsReadInTheFlightsFrame) {
  const ULogFile log(KnownLog(Dir(), true, true));
  const TimedTracks t = ReadPx4Tracks(log);
  EXPECT_EQ(t.groundtruth_columns, (std::vector<std::string>{"x", "y", "z", "yaw"}));
  ASSERT_EQ(t.groundtruth.t.size(), 2u);
  EXPECT_EQ(t.groundtruth.t[0], 0.0) << "on the odometry's clock";
  EXPECT_NEAR(t.groundtruth.t[1], 0.2, 1e-9);
  // NED north 3, east 4, down -1, heading pi/2 (east) -> x east 4, y north 3, z up 1, yaw 0.
  EXPECT_FLOAT_EQ(t.groundtruth.values(0, 0), 4);
  EXPECT_FLOAT_EQ(t.groundtruth.values(0, 1), 3);
  EXPECT_FLOAT_EQ(t.groundtruth.values(0, 2), 1);
  EXPECT_NEAR(t.groundtruth.values(0, 3), 0, 1e-6);
  EXPECT_NEAR(std::abs(t.groundtruth.values(1, 3)), M_PI / 2, 1e-6) << "heading pi (south): yaw -pi/2";
  EXPECT_LT(t.groundtruth.values(1, 3), 0);
  EXPECT_NE(t.source.find("vehicle_local_position_groundtruth"), std::string::npos) << t.source;
  // The odometry is still the EKF's, with its reset.
  EXPECT_FLOAT_EQ(t.odometry.values(0, 0), 2);
  EXPECT_FLOAT_EQ(t.odometry.values(0, 1), 1);
  EXPECT_EQ(t.odometry_resets, (std::vector<double>{t.odometry.t[2]}));
}

// The real sample's numbers in the newer topics: its vehicle_local_position as it is (and again
// as a simulator's ground truth), its actuator_controls_0 as vehicle_torque_setpoint xyz =
// control[0..2] and vehicle_thrust_setpoint xyz = (0, 0, -control[3]), at the same timestamps.
fs::path RepublishedSample(const fs::path& dir) {
  const ULogFile real(Real("px4/sample_log_small.ulg"));
  const auto p = real.Read("vehicle_local_position", {"x", "y", "z", "heading", "xy_reset_counter"});
  const auto c = real.Read("actuator_controls_0", {"control[0]", "control[1]", "control[2]", "control[3]"});
  ULogWriter w;
  const uint16_t pos = w.Add("vehicle_local_position", kLocalPosition);
  const uint16_t gt = w.Add("vehicle_local_position_groundtruth", kLocalPosition);
  const uint16_t torque = w.Add("vehicle_torque_setpoint", kVector);
  const uint16_t thrust = w.Add("vehicle_thrust_setpoint", kVector);
  for (size_t i = 0; i < p.timestamp_us.size(); ++i) {
    const std::string body = Position(float(p.columns[0][i]), float(p.columns[1][i]), float(p.columns[2][i]),
                                      float(p.columns[3][i]), uint8_t(p.columns[4][i]));
    w.Data(pos, p.timestamp_us[i], body);
    w.Data(gt, p.timestamp_us[i], body);
  }
  for (size_t i = 0; i < c.timestamp_us.size(); ++i) {
    const uint64_t ts = c.timestamp_us[i];
    w.Data(torque, ts, Vector(ts, float(c.columns[0][i]), float(c.columns[1][i]), float(c.columns[2][i])));
    w.Data(thrust, ts, Vector(ts, 0, 0, -float(c.columns[3][i])));
  }
  const fs::path path = dir / "republished.ulg";
  w.Save(path);
  return path;
}

TEST(Px4LogTest, TheNewerTopicsGiveTheRealLogsActuatorControlsExactly) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("px4/sample_log_small.ulg"));
  const ULogFile real(Real("px4/sample_log_small.ulg"));
  const ULogFile newer(RepublishedSample(Dir()));
  const TimedTracks a = ReadPx4Tracks(real, "actuator_controls"), b = ReadPx4Tracks(newer);
  EXPECT_TRUE(a.groundtruth.empty()) << "the real (hardware) log has no ground truth";
  EXPECT_EQ(b.action_names, a.action_names);
  ASSERT_EQ(b.actions.t.size(), 1812u) << "every actuator_controls_0 message";
  EXPECT_EQ(b.actions.t, a.actions.t);
  EXPECT_EQ(b.actions.values, a.actions.values) << "yaw, pitch, roll, thrust bit for bit";
  EXPECT_EQ(b.odometry.values, a.odometry.values);
  EXPECT_EQ(b.groundtruth.values, a.odometry.values) << "the ground truth converted like the odometry";
}

// lslam-import of a newer log with real frames (the corridor's JPEGs), then lslam-run with the
// shipped model, which takes its commands; the ground truth makes it to the flight and the run.
TEST(Px4ImportTest, ANewerLogImportsWithItsCommandsAndGroundTruthAndRunsWithTheShippedModel) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("px4/sample_log_small.ulg"));
  LSLAM_SKIP_UNLESS_EXISTS(Real("corridor/ref"));
  const fs::path dir = Dir(), flight = dir / "newer.h5";
  auto r = testing::RunCommand(App("import") + " px4 --ulog " + RepublishedSample(dir).string() + " --images " +
                               Real("corridor/ref") + " --fps 10 --out " + flight.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("actions (yaw, pitch, roll, thrust)"), std::string::npos) << r.output;
  const FlightReader f(flight);
  EXPECT_EQ(f.size(), 65u) << "the 6.5 s log keeps the first 65 frames at 10 frames/s";
  EXPECT_EQ(f.tracks().action_names, (std::vector<std::string>{"yaw", "pitch", "roll", "thrust"}));
  EXPECT_EQ(f.tracks().groundtruth_columns, (std::vector<std::string>{"x", "y", "z", "yaw"}));
  ASSERT_EQ(f.tracks().groundtruth.rows(), 65);
  EXPECT_EQ(f.tracks().groundtruth, f.tracks().odometry) << "here the ground truth is the same positions";
  r = testing::RunCommand(App("run") + " --flight " + flight.string() + " --out " + (dir / "map").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("zero commands"), std::string::npos) << "the model takes these commands: " << r.output;
  EXPECT_NE(r.output.find("map error after alignment"), std::string::npos)
      << "scored against the ground truth: " << r.output;
}

// A log whose commands the model was not trained on (the real sample.ulg's attitude setpoints):
// lslam-run refuses it and names the way out; --actions none runs it on zero commands, with a
// warning; lslam-import --actions none makes a flight without commands.
TEST(Px4ImportTest, AModelRunsWithoutTheLogsCommandsOnlyWhenAskedTo) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("px4/sample.ulg"));
  LSLAM_SKIP_UNLESS_EXISTS(Real("corridor/ref"));
  const fs::path dir = Dir(), flight = dir / "setpoints.h5", bare = dir / "bare.h5";
  auto r = testing::RunCommand(App("import") + " px4 --ulog " + Real("px4/sample.ulg") +
                               " --actions attitude_setpoint --images " + Real("corridor/ref") + " --fps 10 --out " +
                               flight.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("run") + " --flight " + flight.string() + " --out " + (dir / "refused").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("lslam-run: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gives the actions (yaw_sp, pitch_sp, roll_sp, thrust_sp) but the model"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("was trained on (yaw, pitch, roll, thrust); lslam-run --actions none runs the model on zero "
                          "commands instead"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "refused" / "map.json"));

  r = testing::RunCommand(App("run") + " --actions none --flight " + flight.string() + " --out " +
                          (dir / "zeros").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--actions none: the model gets zero commands, not the source's (yaw_sp, pitch_sp, roll_sp, "
                          "thrust_sp)"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(dir / "zeros" / "map.json"));
  std::ifstream summary(dir / "zeros" / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("its commands not used"), std::string::npos) << "the run says what the model got";

  r = testing::RunCommand(App("run") + " --actions zeros --flight " + flight.string() + " --out " +
                          (dir / "x").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--actions"), std::string::npos) << r.output;

  r = testing::RunCommand(App("import") + " px4 --ulog " + Real("px4/sample.ulg") + " --actions none --images " +
                          Real("corridor/ref") + " --fps 10 --out " + bare.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(FlightReader(bare).tracks().action_names, (std::vector<std::string>{"none"}));
  r = testing::RunCommand(App("run") + " --flight " + bare.string() + " --out " + (dir / "bare").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("the posterior gets zero commands"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace lslam
