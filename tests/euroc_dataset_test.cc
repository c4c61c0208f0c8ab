// An EuRoC ASL sequence written here from real frames (the corridor's JPEGs, as PNGs), the real
// cam0 extrinsics and a known ground-truth circle at 200 Hz: read, imported as a flight, mapped;
// and broken copies. The real V1_01 and V1_02 ground truths (../shared) against the camera's
// heading computed apart (tests/python/camera_heading.py).
#include "latentslam/import/euroc_dataset.h"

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

constexpr int64_t kStartNs = 1403636579763555584;  // a real EuRoC start time (MH_01)
constexpr int kFrames = 20;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

// On a circle of radius 2 m at 1 m height, the camera level and facing along it: yaw = t + pi/2.
void Circle(double t, double& x, double& y, double& yaw) {
  x = 2 * std::cos(t), y = 2 * std::sin(t), yaw = std::remainder(t + M_PI / 2, 2 * M_PI);
}

// V1_01's mav0/cam0/sensor.yaml, extrinsics part: the camera's optical axis is nearly the body's z,
// the body's x points up.
constexpr const char* kSensorYaml = R"(%YAML:1.0
sensor_type: camera
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 20
)";

// The body's attitude that puts that camera level at `yaw`: world_from_camera * camera_from_body.
Eigen::Quaterniond BodyFor(double yaw, const Eigen::Quaterniond& body_from_camera) {
  Eigen::Matrix3d level;  // camera x right, y down, z forward, at heading 0
  level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * level) * body_from_camera.inverse();
}

fs::path WriteSequence(const std::string& name) {
  const fs::path root = testing::TestDir("euroc-" + name) / "seq", cam = root / "mav0" / "cam0";
  fs::create_directories(cam / "data");
  fs::create_directories(root / "mav0" / "state_groundtruth_estimate0");
  std::ofstream index(cam / "data.csv");
  index << "#timestamp [ns],filename\n";
  for (int i = 0; i < kFrames; ++i) {
    const int64_t ns = kStartNs + int64_t(i) * 50'000'000;  // 20 Hz
    const cv::Mat img =
        cv::imread(testing::RealDataDir() + "/corridor/ref/" + fmt::format("{:07d}.jpg", i), cv::IMREAD_GRAYSCALE);
    cv::imwrite((cam / "data" / (std::to_string(ns) + ".png")).string(), img);
    index << ns << "," << ns << ".png\n";
  }
  std::ofstream(cam / "sensor.yaml") << kSensorYaml;
  Eigen::Matrix3d r;  // kSensorYaml's rotation
  r << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008, 0.0149672133247, 0.025715529948,
      -0.0257744366974, 0.00375618835797, 0.999660727178;
  const Eigen::Quaterniond body_from_camera(r);
  std::ofstream gt(root / "mav0" / "state_groundtruth_estimate0" / "data.csv");
  gt << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m "
        "s^-1]\n";
  for (int k = -10; k < 200 + 10; ++k) {  // 5 ms apart, from before the first frame to after the last
    const int64_t ns = kStartNs + int64_t(k) * 5'000'000;
    double x, y, yaw;
    Circle(double(k) * 0.005, x, y, yaw);
    const Eigen::Quaterniond q = BodyFor(yaw, body_from_camera);
    gt << fmt::format("{},{:.9f},{:.9f},1.0,{:.12f},{:.12f},{:.12f},{:.12f},0\n", ns, x, y, q.w(), q.x(), q.y(), q.z());
  }
  return root;
}

TEST(EurocDatasetTest, ReadsTheSequenceAndImportsItAtTheFrameTimes) {
  LSLAM_SKIP_UNLESS_EXISTS(testing::RealDataDir() + "/corridor/ref");
  const fs::path root = WriteSequence("good");
  const DatasetRecording d = ReadEurocDataset(root);
  ASSERT_EQ(d.images.size(), size_t(kFrames));
  EXPECT_DOUBLE_EQ(d.times[0], 0.0);
  EXPECT_NEAR(d.times[19], 0.95, 1e-12) << "nanoseconds, relative to the first image";
  EXPECT_EQ(d.tracks.groundtruth.t.size(), 220u);
  EXPECT_NEAR(d.tracks.groundtruth.t[0], -0.05, 1e-12);
  EXPECT_TRUE(d.tracks.action_names.empty());
  auto frames = OpenImageListSource(root.string(), d.images, d.times);
  const fs::path out = root.parent_path() / "flight.h5";
  const ImportSummary s = ImportFlight(*frames, d.tracks, 0.0, out);
  EXPECT_EQ(s.frames, size_t(kFrames));
  const FlightReader flight(out);
  const auto& t = flight.tracks();
  EXPECT_EQ(t.action_names, (std::vector<std::string>{kNoCommandsAction}));
  for (int i = 0; i < kFrames; ++i) {
    double x, y, yaw;
    Circle(t.timestamps[size_t(i)], x, y, yaw);
    EXPECT_NEAR(t.groundtruth(i, 0), x, 1e-4) << i;
    EXPECT_NEAR(t.groundtruth(i, 1), y, 1e-4) << i;
    EXPECT_NEAR(t.groundtruth(i, 2), 1.0, 1e-6) << i;
    EXPECT_NEAR(std::remainder(double(t.groundtruth(i, 3)) - yaw, 2 * M_PI), 0, 1e-4) << "the camera's heading, " << i;
    EXPECT_NEAR(t.groundtruth(i, 4), 0, 1e-6) << "roll " << i;
    EXPECT_NEAR(t.groundtruth(i, 5), 0, 1e-6) << "pitch " << i;
    EXPECT_NEAR(t.odometry(i, 0), t.groundtruth(i, 0), 1e-6) << "odometry stands in from the ground truth";
  }
  // Through the app, then mapped.
  const fs::path app_out = root.parent_path() / "app.h5";
  auto r = testing::RunCommand(App("import") + " euroc --root " + root.string() + " --out " + app_out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("the flight's odometry is its ground truth"), std::string::npos) << r.output;
  r = testing::RunCommand(App("run") + " --log-level warn --flight " + app_out.string() + " --out " +
                          (root.parent_path() / "map").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(EurocDatasetTest, BrokenSequencesNameTheFileTheLineAndTheProblem) {
  LSLAM_SKIP_UNLESS_EXISTS(testing::RealDataDir() + "/corridor/ref");
  const fs::path root = WriteSequence("bad");
  const fs::path cam_csv = root / "mav0" / "cam0" / "data.csv",
                 gt_csv = root / "mav0" / "state_groundtruth_estimate0" / "data.csv";
  const auto error = [&] { return testing::ErrorOf<DataError>([&] { ReadEurocDataset(root); }); };
  {
    std::ofstream(cam_csv, std::ios::app) << "1403636579763555584,again.png\n";  // earlier than the last
  }
  testing::ExpectOneLineWith(error(), {cam_csv.string(), "line 22", "does not increase"});
  { std::ofstream(cam_csv) << "#timestamp [ns],filename\n14036365797635x5584,a.png\n"; }
  testing::ExpectOneLineWith(error(), {cam_csv.string(), "line 2", "timestamp [ns]", "is not an integer"});
  {
    std::ofstream(cam_csv) << "#timestamp [ns],filename\n1403636579763555584,a.png\n";
    std::ofstream(gt_csv) << "#t\n1403636579763555584,1,2\n";
  }
  testing::ExpectOneLineWith(error(), {gt_csv.string(), "line 2", "3 fields, expected at least 8"});
  fs::remove(gt_csv);
  testing::ExpectOneLineWith(error(), {gt_csv.string(), "not found"});
  { std::ofstream(gt_csv) << "#t\n1403636579763555584,1,2,3,1,0,0,0\n"; }
  const fs::path yaml = root / "mav0" / "cam0" / "sensor.yaml";
  std::string text = kSensorYaml;
  std::ofstream(yaml) << text.replace(text.find(" 0.0, 0.0, 0.0, 1.0]"), 20, " 0.0, 0.0, 1.0]");
  testing::ExpectOneLineWith(error(), {yaml.string(), "line 6", "T_BS: 15 numbers, expected 16"});
  text = kSensorYaml;
  std::ofstream(yaml) << text.replace(text.find("0.0148655429818"), 15, "0.0297310859636");  // one element doubled
  testing::ExpectOneLineWith(error(), {yaml.string(), "line 6", "T_BS is not a rigid transform"});
  text = kSensorYaml;
  std::ofstream(yaml) << text.replace(text.find("-0.0257744366974"), 16, "-0.02577443669x4");
  testing::ExpectOneLineWith(error(), {yaml.string(), "line 6", "T_BS: '-0.02577443669x4' is not a number"});
  fs::remove(yaml);
  testing::ExpectOneLineWith(error(), {yaml.string(), "not found", "T_BS"});
  const fs::path out = root.parent_path() / "never.h5";
  const auto r = testing::RunCommand(App("import") + " euroc --root " + root.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The real ground truths: V1_01's first 4.7 s (with its images) and the whole of V1_02 (83 s, no
// images: read beside a one-line image index), each sample against camera_heading.py, which turns
// T_BS's optical axis by the body quaternion by hand. Before issue 26 the stored yaw was the body
// x axis's heading (which points up): on V1_02 17.8 degrees RMS off the camera's, 150.6 at worst,
// 3,669 degrees of turning against the camera's 1,910.
TEST(EurocDatasetTest, TheRealGroundTruthsStoreTheCamerasHeadingComputedApart) {
  const fs::path real = testing::RealDataDir() + "/euroc-v101";
  LSLAM_SKIP_UNLESS_EXISTS(real);
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "Debian's python3 with numpy not found";
  const fs::path yaml = real / "mav0" / "cam0" / "sensor.yaml";
  const fs::path v102 = testing::TestDir("euroc-v102") / "V1_02_medium";
  fs::create_directories(v102 / "mav0" / "cam0");
  fs::create_directories(v102 / "mav0" / "state_groundtruth_estimate0");
  fs::copy_file(yaml, v102 / "mav0" / "cam0" / "sensor.yaml");
  fs::copy_file(real / "v102_state_groundtruth_estimate0.csv",
                v102 / "mav0" / "state_groundtruth_estimate0" / "data.csv");
  std::ofstream(v102 / "mav0" / "cam0" / "data.csv") << "#timestamp [ns],filename\n1403715524907143168,none.png\n";
  for (const auto& [root, samples] : {std::pair{real, 2895L}, std::pair{v102, 16702L}}) {
    const fs::path csv = root / "mav0" / "state_groundtruth_estimate0" / "data.csv";
    const auto r = testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/camera_heading.py euroc " +
                                       csv.string() + " " + yaml.string());
    ASSERT_EQ(r.status, 0) << r.output;
    std::vector<std::array<double, 4>> apart;  // t [ns], yaw, pitch, roll
    std::istringstream lines(r.output);
    for (std::array<double, 4> a; lines >> a[0] >> a[1] >> a[2] >> a[3];) apart.push_back(a);
    const auto gt = ReadEurocDataset(root).tracks.groundtruth.values;
    ASSERT_EQ(gt.rows(), samples) << root;
    ASSERT_EQ(long(apart.size()), samples) << root;
    double worst = 0;
    for (long i = 0; i < samples; ++i) {
      const auto& a = apart[size_t(i)];
      for (const double e : {std::remainder(gt(i, 3) - a[1], 2 * M_PI), double(gt(i, 5)) - a[2],
                             std::remainder(gt(i, 4) - a[3], 2 * M_PI)}) {
        worst = std::max(worst, std::abs(e));
      }
    }
    EXPECT_LT(worst, 1e-6) << root << ": float32's half ulp of pi is 1.2e-7";
  }
  const fs::path out = v102.parent_path() / "v101.h5";
  const auto r =
      testing::RunCommand(App("import") + " --log-level warn euroc --root " + real.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(FlightReader(out).tracks().timestamps.size(), 32u);
}

}  // namespace
}  // namespace lslam
