// An EuRoC ASL sequence written here from real frames (the corridor's JPEGs, as PNGs) and a
// known ground-truth circle at 200 Hz: read, imported as a flight, mapped; and broken copies.
#include "latentslam/io/euroc_dataset.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "flight_fixtures.h"
#include "latentslam/io/flight_import.h"
#include "latentslam/io/image_folder_source.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

constexpr int64_t kStartNs = 1403636579763555584;  // a real EuRoC start time (MH_01)
constexpr int kFrames = 20;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

// On a circle of radius 2 m at 1 m height, facing along it: yaw = t + pi/2.
void Circle(double t, double& x, double& y, double& yaw) {
  x = 2 * std::cos(t), y = 2 * std::sin(t), yaw = std::remainder(t + M_PI / 2, 2 * M_PI);
}

fs::path WriteSequence(const std::string& name) {
  const fs::path root = testing::TestDir("euroc-" + name) / "seq", cam = root / "mav0" / "cam0";
  fs::create_directories(cam / "data");
  fs::create_directories(root / "mav0" / "state_groundtruth_estimate0");
  std::ofstream index(cam / "data.csv");
  index << "#timestamp [ns],filename\n";
  for (int i = 0; i < kFrames; ++i) {
    const int64_t ns = kStartNs + int64_t(i) * 50'000'000;  // 20 Hz
    const cv::Mat img = cv::imread(testing::RealDataDir() + "/corridor/ref/" + fmt::format("{:07d}.jpg", i), cv::IMREAD_GRAYSCALE);
    cv::imwrite((cam / "data" / (std::to_string(ns) + ".png")).string(), img);
    index << ns << "," << ns << ".png\n";
  }
  std::ofstream gt(root / "mav0" / "state_groundtruth_estimate0" / "data.csv");
  gt << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1]\n";
  for (int k = -10; k < 200 + 10; ++k) {  // 5 ms apart, from before the first frame to after the last
    const int64_t ns = kStartNs + int64_t(k) * 5'000'000;
    double x, y, yaw;
    Circle(double(k) * 0.005, x, y, yaw);
    gt << fmt::format("{},{:.9f},{:.9f},1.0,{:.9f},0,0,{:.9f},0\n", ns, x, y, std::cos(yaw / 2), std::sin(yaw / 2));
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
    EXPECT_NEAR(std::remainder(double(t.groundtruth(i, 3)) - yaw, 2 * M_PI), 0, 1e-4) << i;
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
  const fs::path cam_csv = root / "mav0" / "cam0" / "data.csv", gt_csv = root / "mav0" / "state_groundtruth_estimate0" / "data.csv";
  const auto error = [&] { return testing::ErrorOf<DataError>([&] { ReadEurocDataset(root); }); };
  {
    std::ofstream(cam_csv, std::ios::app) << "1403636579763555584,again.png\n";  // earlier than the last
  }
  testing::ExpectOneLineWith(error(), {cam_csv.string(), "line 22", "does not increase"});
  {
    std::ofstream(cam_csv) << "#timestamp [ns],filename\n14036365797635x5584,a.png\n";
  }
  testing::ExpectOneLineWith(error(), {cam_csv.string(), "line 2", "timestamp [ns]", "is not an integer"});
  {
    std::ofstream(cam_csv) << "#timestamp [ns],filename\n1403636579763555584,a.png\n";
    std::ofstream(gt_csv) << "#t\n1403636579763555584,1,2\n";
  }
  testing::ExpectOneLineWith(error(), {gt_csv.string(), "line 2", "3 fields, expected at least 8"});
  fs::remove(gt_csv);
  testing::ExpectOneLineWith(error(), {gt_csv.string(), "not found"});
  const fs::path out = root.parent_path() / "never.h5";
  const auto r = testing::RunCommand(App("import") + " euroc --root " + root.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace lslam
