// PX4 logs as tracks and recordings as flights: the real sample logs with real frames (the
// corridor's JPEGs as an image folder, the drone clip as a video), through the library and
// through lslam-import, then mapped by lslam-run.
#include "latentslam/import/flight_import.h"

#include <gtest/gtest.h>

#include <cmath>

#include "flight_fixtures.h"
#include "latentslam/import/px4_log.h"
#include "latentslam/source/image_folder_source.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string Real(const std::string& rel) { return testing::RealDataDir() + "/" + rel; }
std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }
fs::path Dir() {
  return testing::TestDir("import-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
}

TEST(Px4LogTest, OdometryIsTheEkfPositionInAZUpFrameAndActionsAreTheActuatorControls) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("px4/sample_log_small.ulg"));
  const ULogFile log(Real("px4/sample_log_small.ulg"));
  const TimedTracks t = ReadPx4Tracks(log);
  const auto raw = log.Read("vehicle_local_position", {"x", "y", "z", "heading"});
  ASSERT_EQ(t.odometry.t.size(), raw.timestamp_us.size());
  EXPECT_EQ(t.odometry.t.front(), 0.0);
  EXPECT_NEAR(t.odometry.t.back(), 6.496152, 1e-6);
  for (size_t i : {size_t(0), size_t(300), raw.timestamp_us.size() - 1}) {
    const long r = long(i);
    EXPECT_FLOAT_EQ(t.odometry.values(r, 0), float(raw.columns[1][i])) << "x east = NED y";
    EXPECT_FLOAT_EQ(t.odometry.values(r, 1), float(raw.columns[0][i])) << "y north = NED x";
    EXPECT_FLOAT_EQ(t.odometry.values(r, 2), float(-raw.columns[2][i])) << "z up = -NED z";
    EXPECT_NEAR(std::remainder(double(t.odometry.values(r, 3)) - (M_PI / 2 - raw.columns[3][i]), 2 * M_PI), 0, 1e-6);
  }
  EXPECT_EQ(t.action_names, (std::vector<std::string>{"yaw", "pitch", "roll", "thrust"}));
  const auto c = log.Read("actuator_controls_0", {"control[2]", "control[3]"});
  EXPECT_FLOAT_EQ(t.actions.values(1000, 0), float(c.columns[0][1000])) << "yaw = control[2]";
  EXPECT_FLOAT_EQ(t.actions.values(1000, 3), float(c.columns[1][1000])) << "thrust = control[3]";
  EXPECT_NE(t.source.find("actuator_controls_0"), std::string::npos) << t.source;
  // Setpoints are other commands, with other names; the newer log's thrust is -thrust_body[2].
  const TimedTracks rates = ReadPx4Tracks(log, "rates_setpoint");
  EXPECT_EQ(rates.action_names,
            (std::vector<std::string>{"yaw_rate_sp", "pitch_rate_sp", "roll_rate_sp", "thrust_sp"}));
  const auto r = log.Read("vehicle_rates_setpoint", {"thrust_body[2]"});
  EXPECT_FLOAT_EQ(rates.actions.values(10, 3), float(-r.columns[0][10]));
  testing::ExpectOneLineWith(testing::ErrorOf<ConfigError>([&] { ReadPx4Tracks(log, "joystick"); }),
                             {"--actions: 'joystick' is not one of"});
}

TEST(Px4LogTest, TheOldLogUsesYawAndAttitudeSetpoints) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("px4/sample.ulg"));
  const ULogFile log(Real("px4/sample.ulg"));
  const TimedTracks t = ReadPx4Tracks(log, "attitude_setpoint");
  EXPECT_EQ(t.odometry.t.size(), 678u);
  EXPECT_EQ(t.action_names[0], "yaw_sp");
  const auto a = log.Read("vehicle_attitude_setpoint", {"thrust"});
  EXPECT_FLOAT_EQ(t.actions.values(5, 3), float(a.columns[0][5]));
}

// Synthetic tracks over real frames: each frame gets the odometry interpolated at its time, the
// latest command, and no blend across a reset.
TEST(FlightImportTest, ResamplesTheTracksToTheFrameTimes) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("corridor/ref"));
  TimedTracks tracks;
  tracks.source = "test tracks";
  tracks.odometry.t = {0.0, 1.0, 2.0, 3.0, 20.0};
  tracks.odometry.values.resize(5, 4);
  tracks.odometry.values << 0, 0, 1, 3.0f, 1, 0, 1, -3.0f, 2, 0, 1, 0, 10, 10, 1, 0, 10, 10, 1, 0;
  tracks.odometry_resets = {2.5};
  tracks.action_names = {"a"};
  tracks.actions.t = {0.45, 1.0};
  tracks.actions.values.resize(2, 1);
  tracks.actions.values << 7, 8;
  // Ground truth as the TUM and EuRoC imports give it: yaw and roll go all the way round.
  tracks.groundtruth_columns = {"x", "y", "z", "yaw", "roll", "pitch"};
  tracks.groundtruth.t = {0.0, 1.0, 20.0};
  tracks.groundtruth.values.resize(3, 6);
  tracks.groundtruth.values << 0, 0, 1, 3.0f, -3.0f, 1.0f, 1, 0, 1, -3.0f, 3.0f, -1.0f, 1, 0, 1, -3.0f, 3.0f, -1.0f;
  auto frames = OpenImageFolderSource(Real("corridor/ref"), "", 10);  // frames at 0, 0.1, ...
  const fs::path out = Dir() / "flight.h5";
  const ImportSummary s = ImportFlight(*frames, tracks, 0.0, out);
  EXPECT_EQ(s.frames, 111u);
  EXPECT_EQ(s.resets, 1u);
  const FlightReader flight(out);
  const auto& f = flight.tracks();
  EXPECT_NEAR(f.odometry(5, 0), 0.5, 1e-6) << "halfway from x 0 to 1";
  // Yaw from 3 to -3 rad goes the short way: halfway is pi, not 0.
  EXPECT_NEAR(std::abs(f.odometry(5, 3)), M_PI, 1e-5);
  EXPECT_NEAR(std::abs(f.groundtruth(5, 3)), M_PI, 1e-5) << "the ground truth's yaw";
  EXPECT_NEAR(std::abs(f.groundtruth(5, 4)), M_PI, 1e-5) << "and its roll, the short way round too";
  EXPECT_NEAR(f.groundtruth(5, 5), 0.0, 1e-6) << "pitch, within +-90 degrees, straight";
  EXPECT_NEAR(f.odometry(24, 0), 2, 1e-6) << "2.4 s: before the reset at 2.5 s, the nearer sample";
  EXPECT_NEAR(f.odometry(26, 0), 10, 1e-6) << "2.6 s: after it";
  EXPECT_EQ(f.actions(4, 0), 0) << "before the first command";
  EXPECT_EQ(f.actions(5, 0), 7) << "the latest command";
  EXPECT_EQ(f.actions(10, 0), 8);
  EXPECT_NEAR(f.timestamps[10], 1.0, 1e-9);

  // Out of range of the odometry: a clear error naming both and their times, no file.
  frames = OpenImageFolderSource(Real("corridor/ref"), "", 10);
  const fs::path none = Dir() / "none.h5";
  const std::string e = testing::ErrorOf<DataError>([&] { ImportFlight(*frames, tracks, 100.0, none); });
  testing::ExpectOneLineWith(e, {"do not overlap", "--offset 100", "test tracks (odometry at 0.000 ... 20.000 s)"});
  EXPECT_FALSE(fs::exists(none));
  tracks.odometry.t[2] = 0.5;
  frames = OpenImageFolderSource(Real("corridor/ref"), "", 10);
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ImportFlight(*frames, tracks, 0.0, none); }),
                             {"test tracks: odometry times do not increase at sample 2"});
}

// lslam-import px4 with the real logs and the real drone clip, mapped end to end by lslam-run.
TEST(FlightImportTest, Px4LogsPlusTheDroneClipBecomeFlightsThatLslamRunMaps) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("px4/sample.ulg"));
  LSLAM_SKIP_UNLESS_EXISTS(Real("drone-clip/dataset_drone.mp4"));
  const fs::path dir = Dir();
  for (const auto& [log, frames] : {std::pair{"sample.ulg", 152}, std::pair{"sample_log_small.ulg", 65}}) {
    const fs::path flight = dir / (std::string(log) + ".h5");
    auto r =
        testing::RunCommand(App("import") + " px4 --ulog " + Real("px4/") + log + " --video " +
                            Real("drone-clip/dataset_drone.mp4") + " --crop 160,174,291,218 --out " + flight.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const FlightReader f(flight);
    EXPECT_EQ(int(f.size()), frames) << log << ": the 6.5 s log keeps the clip's first 6.5 s";
    EXPECT_EQ(f.width(), 291);
    r = testing::RunCommand(App("run") + " --log-level warn --flight " + flight.string() + " --out " +
                            (dir / (std::string(log) + "-map")).string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / (std::string(log) + "-map") / "map.json"));
  }
  // Bad input: exit 3, one line naming the file and the problem, no flight.
  const fs::path truncated = dir / "truncated.ulg";
  fs::copy_file(Real("px4/sample_log_small.ulg"), truncated);
  testing::Truncate(truncated, 0.5);
  const fs::path out = dir / "bad.h5";
  auto r = testing::RunCommand(App("import") + " px4 --ulog " + truncated.string() + " --video " +
                               Real("drone-clip/dataset_drone.mp4") + " --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("lslam-import: error: " + truncated.string() + ": truncated"), std::string::npos) << r.output;
  r = testing::RunCommand(App("import") + " px4 --ulog " + Real("px4/sample_log_small.ulg") + " --offset 500 --video " +
                          Real("drone-clip/dataset_drone.mp4") + " --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("do not overlap"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// lslam-import frames: a stretch of real frames alone, held at the origin without commands, as
// lslam-train takes unlabelled video; a range with no frame is refused and writes nothing.
TEST(FlightImportTest, FramesAloneBecomeAFlightWithoutOdometryOrCommands) {
  LSLAM_SKIP_UNLESS_EXISTS(Real("corridor/query"));
  const fs::path dir = Dir(), out = dir / "frames.h5";
  auto r = testing::RunCommand(App("import") + " frames --images " + Real("corridor/query") +
                               " --first 40 --last 54 --fps 5 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const FlightReader flight(out);
  ASSERT_EQ(flight.size(), 15u) << "frames 40 ... 54";
  EXPECT_EQ(flight.width(), 160);
  EXPECT_FALSE(HasCommands(flight.tracks()));
  EXPECT_NEAR(flight.tracks().timestamps.front(), 8.0, 1e-9) << "frame 40 at 5 fps";
  EXPECT_NEAR(flight.tracks().timestamps.back(), 10.8, 1e-9);
  EXPECT_EQ(flight.tracks().odometry.cwiseAbs().maxCoeff(), 0.0f) << "held at the origin";
  // The same frame as the folder's frame 40.
  auto folder = OpenImageFolderSource(Real("corridor/query"), "", 5);
  Frame f;
  for (int i = 0; i <= 40; ++i) ASSERT_TRUE(folder->Next(f));
  cv::Mat first(flight.height(), flight.width(), CV_8UC3);
  flight.ReadFrames(0, 1, first.ptr<uint8_t>());
  EXPECT_EQ(cv::norm(first, f.rgb, cv::NORM_INF), 0.0);

  const fs::path none = dir / "none.h5";
  r = testing::RunCommand(App("import") + " frames --images " + Real("corridor/query") + " --first 111 --out " +
                          none.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--first 111: the recording has no frame from there on"), std::string::npos) << r.output;
  r = testing::RunCommand(App("import") + " frames --images " + Real("corridor/query") + " --first 9 --last 3 --out " +
                          none.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--first 9 --last 3: not a range of frames"), std::string::npos) << r.output;
  r = testing::RunCommand(App("import") + " frames --out " + none.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("exactly one of --video or --images"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(none));
}

TEST(FlightImportTest, UsageErrorsExit2) {
  auto r = testing::RunCommand(App("import") + " --help");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* sub : {"px4", "euroc", "tum", "frames"})
    EXPECT_NE(r.output.find(sub), std::string::npos) << r.output;
  r = testing::RunCommand(App("import"));
  EXPECT_EQ(r.status, 2) << "a subcommand is required: " << r.output;
  r = testing::RunCommand(App("import") + " tum --root /tmp --no-such-flag");
  EXPECT_EQ(r.status, 2) << r.output;
  r = testing::RunCommand(App("import") + " --set a.b=1 tum --root /tmp --out /tmp/never.h5");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("lslam-import has no config"), std::string::npos) << r.output;
  r = testing::RunCommand(App("import") + " px4 --ulog /nonexistent.ulg --out x.h5");
  EXPECT_EQ(r.status, 2) << "CLI11 checks the file exists: " << r.output;
}

}  // namespace
}  // namespace lslam
