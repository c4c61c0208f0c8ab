// A TUM RGB-D sequence written here from real frames (the corridor's JPEGs, as PNGs) and a known
// ground-truth line at 100 Hz with the benchmark's quaternion order: read, imported, mapped; and
// broken copies. Known camera attitudes, the optical axis near vertical among them. The real
// freiburg1_rpy ground truth (../shared) against the heading computed apart
// (tests/python/camera_heading.py).
#include "latentslam/import/tum_rgbd_dataset.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "flight_fixtures.h"
#include "latentslam/import/flight_import.h"
#include "latentslam/source/image_folder_source.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

constexpr double kStart = 1305031102.175304;  // a real TUM start time (freiburg1_xyz)
constexpr int kFrames = 15;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

double Wrap(double a) { return std::remainder(a, 2 * M_PI); }

// The camera of a synthetic flight at this heading, pitch (looking up positive) and roll (right
// side down), built as synth/renderer.cc builds its rays: forward, left and up; the optical frame
// is x = -left, y = -up, z = forward.
Eigen::Quaterniond CameraAt(double yaw, double pitch, double roll) {
  const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  const Eigen::Vector3d left0(-std::sin(yaw), std::cos(yaw), 0), up0 = forward.cross(left0);
  const Eigen::Vector3d left = std::cos(roll) * left0 + std::sin(roll) * up0;
  const Eigen::Vector3d up = std::cos(roll) * up0 - std::sin(roll) * left0;
  Eigen::Matrix3d m;
  m.col(0) = -left, m.col(1) = -up, m.col(2) = forward;
  return Eigen::Quaterniond(m);
}

// groundtruth.txt's line: "t x y z qx qy qz qw".
std::string GroundTruthLine(double t, double x, const Eigen::Quaterniond& q) {
  return fmt::format("{:.4f} {:.4f} 0.0000 1.5000 {:.12f} {:.12f} {:.12f} {:.12f}\n", t, x, q.x(), q.y(), q.z(), q.w());
}

fs::path WriteSequence(const std::string& name) {
  const fs::path root = testing::TestDir("tum-" + name) / "seq";
  fs::create_directories(root / "rgb");
  std::ofstream index(root / "rgb.txt");
  index << "# color images\n# file: 'rgbd_dataset_test.bag'\n# timestamp filename\n";
  for (int i = 0; i < kFrames; ++i) {
    const std::string t = fmt::format("{:.6f}", kStart + 0.0333 * i);
    cv::imwrite((root / "rgb" / (t + ".png")).string(),
                cv::imread(testing::RealDataDir() + "/corridor/query/" + fmt::format("{:07d}.jpg", i)));
    index << t << " rgb/" << t << ".png\n";
  }
  // Along x at 0.5 m/s, a level camera looking 30 degrees left of x.
  std::ofstream gt(root / "groundtruth.txt");
  gt << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (int k = -3; k < 60; ++k) {
    const double t = kStart + 0.01 * k;
    gt << GroundTruthLine(t, 0.5 * (t - kStart), CameraAt(M_PI / 6, 0, 0));
  }
  return root;
}

TEST(TumRgbdDatasetTest, ReadsTheSequenceAndImportsItAtTheFrameTimes) {
  LSLAM_SKIP_UNLESS_EXISTS(testing::RealDataDir() + "/corridor/query");
  const fs::path root = WriteSequence("good");
  const DatasetRecording d = ReadTumRgbdDataset(root);
  ASSERT_EQ(d.images.size(), size_t(kFrames));
  EXPECT_NEAR(d.times[14], 14 * 0.0333, 1e-6);
  EXPECT_EQ(d.tracks.groundtruth.t.size(), 63u);
  auto frames = OpenImageListSource(root.string(), d.images, d.times);
  const fs::path out = root.parent_path() / "flight.h5";
  EXPECT_EQ(ImportFlight(*frames, d.tracks, 0.0, out).frames, size_t(kFrames));
  const FlightReader flight(out);
  const auto& t = flight.tracks();
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_NEAR(t.groundtruth(i, 0), 0.5 * t.timestamps[size_t(i)], 1e-4) << i;
    EXPECT_NEAR(t.groundtruth(i, 2), 1.5, 1e-6);
    EXPECT_NEAR(t.groundtruth(i, 3), M_PI / 6, 1e-5) << "the optical axis's heading (quaternion x, y, z, w)";
    EXPECT_NEAR(t.groundtruth(i, 4), 0, 1e-6);
    EXPECT_NEAR(t.groundtruth(i, 5), 0, 1e-6);
  }
  const fs::path app_out = root.parent_path() / "app.h5";
  // The common flags after the subcommand as before it (issue 26: --check was "not expected").
  auto r = testing::RunCommand(App("import") + " tum --root " + root.string() + " --out " + app_out.string() +
                               " --check --log-level warn");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(app_out)) << "--check writes nothing";
  r = testing::RunCommand(App("import") + " tum --root " + root.string() + " --out " + app_out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("run") + " --log-level warn --flight " + app_out.string() + " --out " +
                          (root.parent_path() / "map").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

// Heading, pitch and roll of known cameras (docs/import.md). Within 0.57 degrees of vertical
// (kNearVerticalAxis) the heading is the image top's (looking down) or bottom's (looking up):
// for a camera built at (yaw, pitch, roll) that is yaw + atan2(sign(sin pitch) sin roll,
// |sin pitch| cos roll), worked out from CameraAt's up vector (yaw - roll looking straight down,
// yaw + roll straight up); roll is then 0.
TEST(TumRgbdDatasetTest, CameraAttitudesAreTheOpticalAxisHeadingAndTheTiltsFromIt) {
  const fs::path root = testing::TestDir("tum-attitudes");
  const double deg = M_PI / 180;
  struct Case {
    double yaw, pitch, roll;     // as built
    double want_yaw, want_roll;  // as stored
  };
  const auto top = [](double yaw, double pitch, double roll) {
    return Wrap(yaw +
                std::atan2(std::copysign(std::sin(roll), std::sin(pitch)), std::abs(std::sin(pitch)) * std::cos(roll)));
  };
  const std::vector<Case> cases = {
      {30 * deg, 0, 0, 30 * deg, 0},
      {-150 * deg, 20 * deg, 10 * deg, -150 * deg, 10 * deg},
      {100 * deg, -60 * deg, -35 * deg, 100 * deg, -35 * deg},
      {170 * deg, 45 * deg, 120 * deg, 170 * deg, 120 * deg},  // upside down, looking up
      {40 * deg, -89 * deg, 25 * deg, 40 * deg, 25 * deg},     // 1 degree from vertical: still the axis
      {40 * deg, -89.8 * deg, 25 * deg, top(40 * deg, -89.8 * deg, 25 * deg), 0},  // looking down
      {40 * deg, 89.8 * deg, 25 * deg, top(40 * deg, 89.8 * deg, 25 * deg), 0},    // looking up
      {40 * deg, -90 * deg, 25 * deg, 15 * deg, 0},                                // straight down
  };
  {
    std::ofstream(root / "rgb.txt") << fmt::format("{:.6f} rgb/a.png\n", kStart);
    std::ofstream gt(root / "groundtruth.txt");
    for (size_t i = 0; i < cases.size(); ++i) {
      const Case& c = cases[i];
      gt << GroundTruthLine(kStart + 0.01 * double(i), 0, CameraAt(c.yaw, c.pitch, c.roll));
    }
  }
  const DatasetRecording d = ReadTumRgbdDataset(root);
  ASSERT_EQ(d.tracks.groundtruth.values.rows(), long(cases.size()));
  EXPECT_EQ(d.tracks.groundtruth_columns, (std::vector<std::string>{"x", "y", "z", "yaw", "roll", "pitch"}));
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const auto v = d.tracks.groundtruth.values.row(long(i));
    // Stored as float32: half an ulp of pi is 1.2e-7; 1e-6 allows that and the 12 decimals written.
    EXPECT_NEAR(Wrap(v(3) - c.want_yaw), 0, 1e-6) << i;
    EXPECT_NEAR(Wrap(v(4) - c.want_roll), 0, 1e-6) << i;
    EXPECT_NEAR(v(5), c.pitch, 1e-6) << i;
    EXPECT_EQ(d.tracks.odometry.values(long(i), 3), v(3)) << "the odometry's yaw is the heading too";
  }
}

// The real freiburg1_rpy ground truth (100 Hz motion capture, z up: ../shared/data/real/README.md
// and docs/import.md say how that was found) against tests/python/camera_heading.py, which turns
// the optical axis by the quaternion by hand: every sample's heading, pitch and roll, then every
// imported frame's, which must lie between its two neighbouring samples' (the importer
// interpolates them linearly, yaw on the shorter arc). Before issue 26 the stored yaw was the
// camera x axis's heading: 85.6 degrees RMS off the optical axis's (30.3 after its mean offset),
// and over frames 166 -> 173 (the 498 -> 520 of the 30 Hz sequence) it went 104 -> -172
// degrees while the optical axis turned 5.
TEST(TumRgbdDatasetTest, TheRealSequenceStoresTheOpticalAxisHeadingComputedApart) {
  const fs::path root = testing::RealDataDir() + "/tum-fr1-rpy";
  LSLAM_SKIP_UNLESS_EXISTS(root);
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "Debian's python3 with numpy not found";
  const auto r = testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/camera_heading.py tum " +
                                     (root / "groundtruth.txt").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::vector<std::array<double, 4>> apart;  // t, yaw, pitch, roll
  std::istringstream lines(r.output);
  for (std::array<double, 4> a; lines >> a[0] >> a[1] >> a[2] >> a[3];) apart.push_back(a);
  const DatasetRecording d = ReadTumRgbdDataset(root);
  const auto& gt = d.tracks.groundtruth.values;
  ASSERT_EQ(long(apart.size()), gt.rows());
  ASSERT_EQ(apart.size(), 2742u);
  double worst = 0;
  for (long i = 0; i < gt.rows(); ++i) {
    const auto& a = apart[size_t(i)];
    for (const double e : {Wrap(gt(i, 3) - a[1]), double(gt(i, 5)) - a[2], Wrap(gt(i, 4) - a[3])}) {
      worst = std::max(worst, std::abs(e));
    }
  }
  EXPECT_LT(worst, 1e-6) << "float32's half ulp of pi is 1.2e-7";

  const fs::path out = testing::TestDir("tum-real") / "fr1rpy.h5";
  const auto imported =
      testing::RunCommand(App("import") + " --log-level warn tum --root " + root.string() + " --out " + out.string());
  ASSERT_EQ(imported.status, 0) << imported.output;
  const FlightReader flight(out);
  const auto& t = flight.tracks();
  ASSERT_EQ(t.timestamps.size(), 241u);
  const double t0 = std::stod(ReadIndex(root / "rgb.txt", ' ', 2).front().fields[0]);
  // A value interpolated between a and b (yaw: along the shorter arc), float32 kept.
  const auto between = [](double v, double a, double b, bool angle) {
    const double span = angle ? Wrap(b - a) : b - a, from_a = angle ? Wrap(v - a) : v - a;
    return std::min(0.0, span) - 1e-5 <= from_a && from_a <= std::max(0.0, span) + 1e-5;
  };
  for (size_t i = 0; i < t.timestamps.size(); ++i) {
    const double when = t0 + t.timestamps[i];
    size_t j = 0;
    while (j + 2 < apart.size() && apart[j + 1][0] <= when) ++j;
    const auto &a = apart[j], &b = apart[j + 1];
    ASSERT_LE(a[0], when + 1e-4) << i;
    ASSERT_GE(b[0], when - 1e-4) << i;
    EXPECT_TRUE(between(t.groundtruth(long(i), 3), a[1], b[1], true)) << "yaw, frame " << i;
    EXPECT_TRUE(between(t.groundtruth(long(i), 5), a[2], b[2], false)) << "pitch, frame " << i;
    EXPECT_TRUE(between(t.groundtruth(long(i), 4), a[3], b[3], false)) << "roll, frame " << i;
    EXPECT_EQ(t.odometry(long(i), 3), t.groundtruth(long(i), 3)) << i;
  }
  // The frames: the optical axis turns 4.9 degrees there (camera_heading.py), the old yaw
  // turned 84.
  EXPECT_LT(std::abs(Wrap(t.groundtruth(173, 3) - t.groundtruth(166, 3))), 10 * M_PI / 180);
}

TEST(TumRgbdDatasetTest, BrokenSequencesNameTheFileTheLineAndTheProblem) {
  LSLAM_SKIP_UNLESS_EXISTS(testing::RealDataDir() + "/corridor/query");
  const fs::path root = WriteSequence("bad");
  const auto error = [&] { return testing::ErrorOf<DataError>([&] { ReadTumRgbdDataset(root); }); };
  { std::ofstream(root / "groundtruth.txt", std::ios::app) << "1305031103.0 0 0 1.5 0 0 zero 1\n"; }
  testing::ExpectOneLineWith(error(), {(root / "groundtruth.txt").string(), "line 66", "qz", "'zero' is not a number"});
  { std::ofstream(root / "rgb.txt", std::ios::app) << "1305031102.000000 rgb/early.png\n"; }
  testing::ExpectOneLineWith(error(), {(root / "rgb.txt").string(), "line 19", "does not increase"});
  fs::remove(root / "rgb.txt");
  testing::ExpectOneLineWith(error(), {(root / "rgb.txt").string(), "not found"});
  const auto r = testing::RunCommand(App("import") + " tum --root " + root.string() + " --out " +
                                     (root.parent_path() / "never.h5").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_FALSE(fs::exists(root.parent_path() / "never.h5"));
}

}  // namespace
}  // namespace lslam
