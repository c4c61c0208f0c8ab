// A TUM RGB-D sequence written here from real frames (the corridor's JPEGs, as PNGs) and a known
// ground-truth line at 100 Hz with the benchmark's quaternion order: read, imported, mapped; and
// broken copies.
#include "latentslam/io/tum_rgbd_dataset.h"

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

constexpr double kStart = 1305031102.175304;  // a real TUM start time (freiburg1_xyz)
constexpr int kFrames = 15;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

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
  // Along x at 0.5 m/s, turned 30 degrees about z: q = (x, y, z, w) = (0, 0, sin 15, cos 15).
  std::ofstream gt(root / "groundtruth.txt");
  gt << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (int k = -3; k < 60; ++k) {
    const double t = kStart + 0.01 * k;
    gt << fmt::format("{:.4f} {:.4f} 0.0000 1.5000 0 0 {:.6f} {:.6f}\n", t, 0.5 * (t - kStart),
                      std::sin(M_PI / 12), std::cos(M_PI / 12));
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
    EXPECT_NEAR(t.groundtruth(i, 3), M_PI / 6, 1e-5) << "yaw from the quaternion (x, y, z, w order)";
    EXPECT_NEAR(t.groundtruth(i, 4), 0, 1e-6);
  }
  const fs::path app_out = root.parent_path() / "app.h5";
  auto r = testing::RunCommand(App("import") + " tum --root " + root.string() + " --out " + app_out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("run") + " --log-level warn --flight " + app_out.string() + " --out " +
                          (root.parent_path() / "map").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(TumRgbdDatasetTest, BrokenSequencesNameTheFileTheLineAndTheProblem) {
  LSLAM_SKIP_UNLESS_EXISTS(testing::RealDataDir() + "/corridor/query");
  const fs::path root = WriteSequence("bad");
  const auto error = [&] { return testing::ErrorOf<DataError>([&] { ReadTumRgbdDataset(root); }); };
  {
    std::ofstream(root / "groundtruth.txt", std::ios::app) << "1305031103.0 0 0 1.5 0 0 zero 1\n";
  }
  testing::ExpectOneLineWith(error(), {(root / "groundtruth.txt").string(), "line 66", "qz", "'zero' is not a number"});
  {
    std::ofstream(root / "rgb.txt", std::ios::app) << "1305031102.000000 rgb/early.png\n";
  }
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
