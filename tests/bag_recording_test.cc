// ROS 1 bags written here by the real rosbag writer (python3-rosbag): the corridor's real JPEGs as
// CompressedImage with poses, in every chunk compression, and a flight round-tripped through a bag
// of raw Images (tools/ros/flight_to_bag.py); then broken bags.
#include "latentslam/ros/bag_recording.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "flight_fixtures.h"
#include "latentslam/import/flight_import.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }
const std::string kPython = "/usr/bin/python3";
std::string Corridor() { return testing::RealDataDir() + "/corridor/ref"; }

fs::path WriteBag(const fs::path& dir, const std::string& name, const std::string& extra) {
  const fs::path bag = dir / name;
  const auto r = testing::RunCommand(kPython + " " + LSLAM_SOURCE_DIR + "/tests/python/write_bag.py " + bag.string() +
                                     " " + Corridor() + " 30 " + extra);
  EXPECT_EQ(r.status, 0) << r.output;
  return bag;
}

TEST(BagRecordingTest, CompressedJpegsPosesAndGroundTruthInEveryChunkCompression) {
  LSLAM_SKIP_UNLESS_EXISTS(Corridor());
  const fs::path dir = testing::TestDir("bag-compressed");
  for (const std::string c : {"none", "bz2", "lz4"}) {
    const fs::path bag = WriteBag(dir, c + ".bag", "--compression " + c);
    const RosBagFile file(bag);
    EXPECT_NE(ros1::DescribeTopics(file).find("/camera/compressed (sensor_msgs/CompressedImage, 30 messages)"),
              std::string::npos)
        << ros1::DescribeTopics(file);
    ros1::BagRecording r = ros1::OpenBagRecording(bag, {"/camera/compressed", "/pose", "/truth"});
    ASSERT_EQ(r.tracks.odometry.t.size(), 30u) << c;
    EXPECT_NEAR(r.tracks.odometry.values(7, 0), 0.35, 1e-6);
    EXPECT_NEAR(r.tracks.odometry.values(7, 2), 1.0, 1e-6);
    EXPECT_NEAR(r.tracks.odometry.values(7, 3), 0.3, 1e-6);
    EXPECT_NEAR(r.tracks.groundtruth.t.front(), -0.05, 1e-6) << "seconds since the first image";
    const fs::path out = dir / (c + ".h5");
    EXPECT_EQ(ImportFlight(*r.frames, r.tracks, 0.0, out).frames, 30u);
    const FlightReader flight(out);
    std::vector<uint8_t> rgb(flight.frame_bytes());
    for (size_t i : {size_t(0), size_t(17), size_t(29)}) {
      flight.ReadFrames(i, 1, rgb.data());
      cv::Mat expected = cv::imread(Corridor() + "/" + fmt::format("{:07d}.jpg", i));
      cv::cvtColor(expected, expected, cv::COLOR_BGR2RGB);
      ASSERT_EQ(expected.total() * 3, rgb.size());
      EXPECT_EQ(std::memcmp(expected.data, rgb.data(), rgb.size()), 0) << c << ": frame " << i << " is the JPEG's";
      EXPECT_NEAR(flight.tracks().timestamps[i], 0.1 * double(i), 1e-6);
      EXPECT_NEAR(flight.tracks().groundtruth(long(i), 0), 0.05 * double(i), 1e-5);
    }
  }
}

// The camera of a PX4 flight from a bag: the real log with the bag's real JPEGs, aligned by time.
TEST(BagRecordingTest, APx4LogTakesItsCameraFromABag) {
  LSLAM_SKIP_UNLESS_EXISTS(Corridor());
  LSLAM_SKIP_UNLESS_EXISTS(testing::RealDataDir() + "/px4/sample_log_small.ulg");
  const fs::path dir = testing::TestDir("bag-px4");
  const fs::path bag = WriteBag(dir, "camera.bag", "--compression lz4"), out = dir / "px4.h5";
  const auto r =
      testing::RunCommand(App("import") + " px4 --ulog " + testing::RealDataDir() + "/px4/sample_log_small.ulg --bag " +
                          bag.string() + " --image-topic /camera/compressed --offset 1.5 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const FlightReader flight(out);
  EXPECT_EQ(flight.size(), 30u);
  EXPECT_NEAR(flight.tracks().timestamps.front(), 1.5, 1e-6) << "the bag's first image at 1.5 s of the log";
  EXPECT_EQ(flight.tracks().action_names, (std::vector<std::string>{"yaw", "pitch", "roll", "thrust"}));
}

TEST(BagRecordingTest, AFlightRoundTripsThroughABagOfRawImages) {
  const fs::path dir = testing::TestDir("bag-roundtrip");
  const fs::path flight = dir / "tiny.h5", bag = dir / "tiny.bag", back = dir / "back.h5";
  auto r = testing::RunCommand(App("synth") + " --preset tiny --log-level warn --out " + flight.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(kPython + " " + LSLAM_SOURCE_DIR + "/tools/ros/flight_to_bag.py " + flight.string() + " " +
                          bag.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("import") + " bag --bag " + bag.string() +
                          " --image-topic /camera/image_raw --odom-topic /odom --out " + back.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const FlightReader a(flight), b(back);
  ASSERT_EQ(a.size(), b.size());
  std::vector<uint8_t> fa(a.frame_bytes() * a.size()), fb(b.frame_bytes() * b.size());
  a.ReadFrames(0, a.size(), fa.data());
  b.ReadFrames(0, b.size(), fb.data());
  EXPECT_EQ(fa, fb) << "every pixel of every frame";
  for (size_t i = 0; i < a.size(); i += 37) {
    EXPECT_NEAR(b.tracks().timestamps[i], a.tracks().timestamps[i] - a.tracks().timestamps[0], 1e-6);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(b.tracks().odometry(long(i), k), a.tracks().odometry(long(i), k), 1e-5);
  }
  EXPECT_FALSE(HasCommands(b.tracks())) << "a bag without commands";
}

TEST(BagRecordingTest, TopicsAreListedWhenNotGivenAndBadBagsAreNamed) {
  LSLAM_SKIP_UNLESS_EXISTS(Corridor());
  const fs::path dir = testing::TestDir("bag-bad");
  const fs::path bag = WriteBag(dir, "good.bag", ""), out = dir / "never.h5";
  const std::string import = App("import") + " bag --out " + out.string() + " --bag ";
  auto r = testing::RunCommand(import + bag.string());
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(
      r.output.substr(0, r.output.find_last_not_of('\n') + 1),
      {"--image-topic: not given; the bag's topics: /camera/compressed (sensor_msgs/CompressedImage, "
       "30 messages), /pose (geometry_msgs/PoseStamped, 30 messages), /truth (nav_msgs/Odometry"});
  r = testing::RunCommand(import + bag.string() + " --image-topic /pose --odom-topic /pose");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(
      r.output.find(bag.string() + ": /pose (--image-topic) holds geometry_msgs/PoseStamped, not sensor_msgs/Image or"),
      std::string::npos)
      << r.output;
  r = testing::RunCommand(import + bag.string() + " --image-topic /camera/compressed --odom-topic /odom");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find(bag.string() + ": /odom (--odom-topic) is not in the bag; its topics: /camera/compressed"),
            std::string::npos)
      << r.output;

  const auto copy = [&](const std::string& name, const std::function<void(std::string&)>& edit) {
    std::ifstream in(bag, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    edit(bytes);
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  const std::string topics = " --image-topic /camera/compressed --odom-topic /pose";
  const auto expect_bad = [&](const std::string& path, const std::string& problem) {
    const auto res = testing::RunCommand(import + path + topics);
    EXPECT_EQ(res.status, 3) << res.output;
    EXPECT_NE(res.output.find("lslam-import: error: " + path + ": " + problem), std::string::npos) << res.output;
    EXPECT_FALSE(fs::exists(out));
  };
  expect_bad(copy("magic.bag", [](std::string& b) { b[1] = 'X'; }), "not a ROS bag");
  expect_bad(copy("v12.bag", [](std::string& b) { b.replace(9, 3, "1.2"); }), "a ROS bag of version 1.2");
  // The bag header's index_pos is the first field after its 4-byte header length: "index_pos=" + 8 bytes.
  expect_bad(copy("unindexed.bag",
                  [](std::string& b) {
                    const size_t at = b.find("index_pos=") + 10;
                    std::fill(b.begin() + long(at), b.begin() + long(at) + 8, '\0');
                  }),
             "not indexed");
  expect_bad(copy("truncated.bag", [](std::string& b) { b.resize(b.size() / 2); }), "not indexed");
  const fs::path reordered = WriteBag(dir, "reordered.bag", "--reorder");
  r = testing::RunCommand(import + reordered.string() + topics);
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find(reordered.string() + " (/pose): odometry times do not increase at sample 5"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace lslam
