#include "latentslam/io/capture_source.h"
#include "latentslam/io/flight_source.h"
#include "latentslam/io/image_folder_source.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

const std::string kReal = std::string(LSLAM_SOURCE_DIR) + "/../shared/data/real";
const std::string kDroneClip = kReal + "/drone-clip/dataset_drone.mp4";
const cv::Rect kDroneCrop(160, 174, 291, 218);

#define SKIP_UNLESS_EXISTS(path)                                                     \
  if (!fs::exists(path)) GTEST_SKIP() << "real sample data not found: " << (path)

// Runs `open` and returns the message of the exception of type E it throws ("" if none).
template <class E, class F>
std::string ErrorOf(F&& open) {
  try {
    open();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "";
}

void ExpectOneLineWith(const std::string& message, const std::vector<std::string>& parts) {
  EXPECT_FALSE(message.empty());
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const auto& p : parts) EXPECT_NE(message.find(p), std::string::npos) << message;
}

TEST(FrameSourceTest, FlightGivesEveryFrameBitExactly) {
  const fs::path dir = testing::TestDir("frame-source-flight");
  for (const bool gt : {true, false}) {
    const testing::SampleFlight f = testing::MakeSampleFlight(11, 9, 14, gt);
    const fs::path path = dir / (gt ? "gt.h5" : "nogt.h5");
    testing::WriteSampleFlight(path, f);
    auto source = OpenFlightSource(path.string());
    EXPECT_EQ(source->action_names(), f.tracks.action_names);
    EXPECT_NEAR(source->frame_rate_hz(), 10.0, 1e-6);
    EXPECT_NE(source->label().find(path.string()), std::string::npos);
    Frame frame;
    size_t n = 0;
    const size_t bytes = 9 * 14 * 3;
    const uchar* buffer = nullptr;
    while (source->Next(frame)) {
      const auto r = static_cast<Eigen::Index>(n);
      ASSERT_LT(n, f.size());
      EXPECT_EQ(frame.index, static_cast<int64_t>(n));
      EXPECT_EQ(frame.timestamp, f.tracks.timestamps[n]);
      ASSERT_EQ(frame.rgb.type(), CV_8UC3);
      ASSERT_EQ(frame.rgb.rows, 9);
      ASSERT_EQ(frame.rgb.cols, 14);
      ASSERT_TRUE(frame.rgb.isContinuous());
      EXPECT_EQ(std::memcmp(frame.rgb.data, f.rgb.data() + n * bytes, bytes), 0) << "frame " << n;
      if (n > 0) {
        EXPECT_EQ(frame.rgb.data, buffer) << "the frame buffer is reused";
      }
      buffer = frame.rgb.data;
      ASSERT_TRUE(frame.odometry.has_value());
      EXPECT_EQ(*frame.odometry, Eigen::Vector4f(f.tracks.odometry.row(r).transpose()));
      ASSERT_EQ(frame.action.size(), 4u);
      for (int a = 0; a < 4; ++a) EXPECT_EQ(frame.action[size_t(a)], f.tracks.actions(r, a));
      ASSERT_EQ(frame.groundtruth.has_value(), gt);
      if (gt) {
        EXPECT_EQ(*frame.groundtruth, Eigen::VectorXf(f.tracks.groundtruth.row(r).transpose()));
      }
      ++n;
    }
    EXPECT_EQ(n, f.size());
    EXPECT_FALSE(source->Next(frame)) << "stays at the end";
  }
}

TEST(FrameSourceTest, BadFlightIsADataError) {
  const fs::path path = testing::TestDir("frame-source-badflight") / "missing.h5";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenFlightSource(path.string()); }),
                    {path.string()});
}

TEST(FrameSourceTest, DroneClipWithCropGivesRgbFrames) {
  SKIP_UNLESS_EXISTS(kDroneClip);
  auto source = OpenVideoSource(kDroneClip, kDroneCrop);
  EXPECT_NEAR(source->frame_rate_hz(), 10.0, 1e-6);
  EXPECT_TRUE(source->action_names().empty());
  EXPECT_NE(source->label().find("291x218"), std::string::npos) << source->label();
  cv::VideoCapture bgr_reader(kDroneClip);
  ASSERT_TRUE(bgr_reader.isOpened());
  Frame frame;
  cv::Mat bgr;
  int n = 0;
  const uchar* buffer = nullptr;
  while (source->Next(frame)) {
    ASSERT_TRUE(bgr_reader.read(bgr));
    if (n > 0) {
      EXPECT_EQ(frame.rgb.data, buffer) << "the frame buffer is reused";
    }
    buffer = frame.rgb.data;
    EXPECT_EQ(frame.index, n);
    EXPECT_NEAR(frame.timestamp, n / 10.0, 1e-9);
    ASSERT_EQ(frame.rgb.type(), CV_8UC3);
    ASSERT_EQ(frame.rgb.cols, 291);
    ASSERT_EQ(frame.rgb.rows, 218);
    ASSERT_TRUE(frame.rgb.isContinuous());
    EXPECT_FALSE(frame.odometry.has_value());
    EXPECT_TRUE(frame.action.empty());
    EXPECT_FALSE(frame.groundtruth.has_value());
    if (n == 40) {
      // Same frame read as BGR: channels reversed, cropped at (160, 174).
      int checked = 0;
      for (const cv::Point p : {cv::Point(0, 0), cv::Point(100, 50), cv::Point(290, 217)}) {
        const cv::Vec3b rgb = frame.rgb.at<cv::Vec3b>(p);
        const cv::Vec3b b = bgr.at<cv::Vec3b>(p + kDroneCrop.tl());
        EXPECT_EQ(rgb[0], b[2]);
        EXPECT_EQ(rgb[1], b[1]);
        EXPECT_EQ(rgb[2], b[0]);
        checked += b[0] != b[2];
      }
      EXPECT_GT(checked, 0) << "pick pixels where red and blue differ";
    }
    ++n;
  }
  EXPECT_EQ(n, 152);
  EXPECT_FALSE(source->Next(frame));
}

TEST(FrameSourceTest, CropOutsideTheVideoFrameIsAConfigError) {
  SKIP_UNLESS_EXISTS(kDroneClip);
  const std::string m =
      ErrorOf<ConfigError>([&] { OpenVideoSource(kDroneClip, cv::Rect(1200, 900, 291, 218)); });
  ExpectOneLineWith(m, {kDroneClip, "--crop 1200,900,291,218", "1280x960"});
}

TEST(FrameSourceTest, NonVideoFilesAreDataErrors) {
  const fs::path dir = testing::TestDir("frame-source-notvideo");
  const fs::path text = dir / "notes.mp4";
  std::ofstream(text) << "this is not a video\n";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenVideoSource(text.string(), std::nullopt); }),
                    {text.string(), "cannot be opened"});
  const fs::path missing = dir / "missing.mp4";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenVideoSource(missing.string(), std::nullopt); }),
                    {missing.string(), "no such file"});
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenVideoSource(dir.string(), std::nullopt); }),
                    {dir.string(), "folder"});
}

TEST(FrameSourceTest, CameraThatCannotBeOpenedIsADataError) {
  ExpectOneLineWith(ErrorOf<DataError>([] { OpenCameraSource(-1, std::nullopt); }),
                    {"camera -1", "cannot be opened"});
}

TEST(FrameSourceTest, ParsesCrop) {
  EXPECT_EQ(ParseCrop("160,174,291,218"), cv::Rect(160, 174, 291, 218));
  EXPECT_EQ(ParseCrop(" 0, 0, 1, 2 "), cv::Rect(0, 0, 1, 2));
  for (const std::string bad : {"", "1,2,3", "1,2,3,4,5", "a,b,c,d", "1.5,2,3,4", "-1,0,10,10",
                                "0,0,0,10", "0,0,10,-3"}) {
    ExpectOneLineWith(ErrorOf<ConfigError>([&] { ParseCrop(bad); }), {"--crop " + bad, "x,y,w,h"});
  }
}

TEST(FrameSourceTest, CorridorFolderGives111Frames) {
  const std::string dir = kReal + "/corridor/ref";
  SKIP_UNLESS_EXISTS(dir);
  auto source = OpenImageFolderSource(dir, "");
  EXPECT_NEAR(source->frame_rate_hz(), 10.0, 1e-9);
  Frame frame;
  int n = 0;
  while (source->Next(frame)) {
    EXPECT_EQ(frame.index, n);
    EXPECT_NEAR(frame.timestamp, n / 10.0, 1e-9);
    ASSERT_EQ(frame.rgb.cols, 160);
    ASSERT_EQ(frame.rgb.rows, 120);
    ASSERT_EQ(frame.rgb.type(), CV_8UC3);
    EXPECT_FALSE(frame.odometry.has_value());
    ++n;
  }
  EXPECT_EQ(n, 111);
  // Frame 7 is 0000007.jpg, in RGB order.
  auto again = OpenImageFolderSource(dir, "");
  for (int i = 0; i <= 7; ++i) ASSERT_TRUE(again->Next(frame));
  cv::Mat bgr = cv::imread(dir + "/0000007.jpg", cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(rgb, frame.rgb, cv::NORM_INF), 0.0);
}

// A folder of `n` small PNGs named out of lexical order (img1, img2, ..., img10, ...); image i
// is filled with colour (i, 2i, 3i) in RGB.
fs::path MakeImageFolder(const std::string& name, int n, cv::Size size = {8, 6}) {
  const fs::path dir = testing::TestDir(name);
  for (int i = 0; i < n; ++i) {
    const cv::Mat bgr(size, CV_8UC3, cv::Scalar(3 * i, 2 * i, i));
    cv::imwrite((dir / ("img" + std::to_string(i + 1) + ".png")).string(), bgr);
  }
  std::ofstream(dir / "readme.txt") << "not an image\n";
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(FrameSourceTest, ImageFolderInNaturalOrderWithOdometry) {
  const fs::path dir = MakeImageFolder("frame-source-images", 12);
  const fs::path csv = dir / "odometry.csv";
  std::string text = "frame, timestamp ,x,y,z,yaw,quality\r\n";
  for (int i = 0; i < 12; ++i) {
    text += std::to_string(i + 1) + "," + std::to_string(5 + 0.2 * i) + "," + std::to_string(i) +
            ".5," + std::to_string(-i) + ",1.25," + std::to_string(0.1 * i) + ",good\r\n";
  }
  WriteText(csv, text + "\n");
  auto source = OpenImageFolderSource(dir.string(), csv.string());
  EXPECT_NEAR(source->frame_rate_hz(), 5.0, 1e-6);
  Frame frame;
  int n = 0;
  while (source->Next(frame)) {
    ASSERT_EQ(frame.rgb.size(), cv::Size(8, 6));
    const cv::Vec3b px = frame.rgb.at<cv::Vec3b>(3, 4);
    EXPECT_EQ(px, cv::Vec3b(uchar(n), uchar(2 * n), uchar(3 * n))) << "img" << n + 1 << ", RGB";
    EXPECT_NEAR(frame.timestamp, 5 + 0.2 * n, 1e-9);
    ASSERT_TRUE(frame.odometry.has_value());
    EXPECT_FLOAT_EQ((*frame.odometry)[0], float(n) + 0.5f);
    EXPECT_FLOAT_EQ((*frame.odometry)[1], float(-n));
    EXPECT_FLOAT_EQ((*frame.odometry)[2], 1.25f);
    EXPECT_NEAR((*frame.odometry)[3], 0.1 * n, 1e-6);
    ++n;
  }
  EXPECT_EQ(n, 12);

  // Without z, timestamps or frame: z = 0, timestamps from the given rate.
  text = "yaw,y,x\n";
  for (int i = 0; i < 12; ++i) text += "0.5,1," + std::to_string(i) + "\n";
  WriteText(csv, text);
  source = OpenImageFolderSource(dir.string(), csv.string(), 4.0);
  EXPECT_EQ(source->frame_rate_hz(), 4.0);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(source->Next(frame));
    EXPECT_EQ(frame.timestamp, i / 4.0);
    EXPECT_EQ(*frame.odometry, Eigen::Vector4f(float(i), 1, 0, 0.5f));
  }
}

// Velocity odometry: vx, vy (m/s) and vyaw (rad/s) in the body frame instead of poses.
TEST(FrameSourceTest, ImageFolderWithVelocityOdometry) {
  const fs::path dir = MakeImageFolder("frame-source-velocity", 4);
  WriteText(dir / "v.csv", "timestamp,vx,vy,vyaw\n0,0.5,0,0.1\n0.1,0.6,0.05,0.2\n0.2,0.7,0,0\n0.3,0.8,0,-0.1\n");
  auto source = OpenImageFolderSource(dir.string(), (dir / "v.csv").string());
  Frame frame;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(source->Next(frame));
    EXPECT_FALSE(frame.odometry.has_value());
    ASSERT_TRUE(frame.velocity.has_value());
    EXPECT_FLOAT_EQ((*frame.velocity)[0], 0.5f + 0.1f * float(i));
  }
  EXPECT_FLOAT_EQ((*frame.velocity)[2], -0.1f);
  WriteText(dir / "bad.csv", "timestamp,vx,vyaw\n0,1,2\n");
  try {
    OpenImageFolderSource(dir.string(), (dir / "bad.csv").string());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("column vy: missing from the header"), std::string::npos) << e.what();
  }
}

TEST(FrameSourceTest, BadOdometryCsvsNameFileLineAndColumn) {
  const fs::path dir = MakeImageFolder("frame-source-badcsv", 3);
  const fs::path csv = dir / "odometry.csv";
  auto error = [&](const std::string& text) {
    WriteText(csv, text);
    return ErrorOf<DataError>([&] { OpenImageFolderSource(dir.string(), csv.string()); });
  };
  ExpectOneLineWith(error("x,y,z\n0,0,0\n1,0,0\n2,0,0\n"),
                    {csv.string(), "line 1", "column yaw", "missing"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,zero,0\n2,0,0\n"),
                    {csv.string(), "line 3", "column y", "'zero' is not a finite number"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,0\n2,0,0\n"),
                    {csv.string(), "line 3", "column yaw", "missing"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,0,0\n"),
                    {csv.string(), "line 3", "2 rows", "3 images"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,0,0\n2,0,0\n3,0,0\n"),
                    {csv.string(), "line 5", "more rows than the 3 images"});
  ExpectOneLineWith(error("x,y,yaw,frame\n0,0,0,0\n1,0,0,2\n2,0,0,3\n"),
                    {csv.string(), "line 3", "column frame", "expected 1"});
  ExpectOneLineWith(error("x,y,yaw,time\n0,0,0,1\n1,0,0,1\n2,0,0,3\n"),
                    {csv.string(), "line 3", "column time", "not after"});
  ExpectOneLineWith(error(""), {csv.string(), "line 1", "no header"});
  const fs::path missing = dir / "nope.csv";
  ExpectOneLineWith(
      ErrorOf<DataError>([&] { OpenImageFolderSource(dir.string(), missing.string()); }),
      {missing.string(), "cannot be opened"});
}

TEST(FrameSourceTest, BadImageFoldersAreDataErrors) {
  const fs::path empty = testing::TestDir("frame-source-empty");
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenImageFolderSource(empty.string(), ""); }),
                    {empty.string(), "no .png, .jpg or .jpeg"});
  ExpectOneLineWith(
      ErrorOf<DataError>([&] { OpenImageFolderSource((empty / "none").string(), ""); }),
      {(empty / "none").string(), "no such folder"});

  // A frame of another size fails when it is reached, naming it.
  const fs::path dir = MakeImageFolder("frame-source-sizes", 3);
  cv::imwrite((dir / "img3.png").string(), cv::Mat(7, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  auto source = OpenImageFolderSource(dir.string(), "");
  Frame frame;
  ASSERT_TRUE(source->Next(frame));
  ASSERT_TRUE(source->Next(frame));
  ExpectOneLineWith(ErrorOf<DataError>([&] { source->Next(frame); }),
                    {(dir / "img3.png").string(), "8x7", "img1.png is 8x6"});

  // A file that is not really an image.
  const fs::path broken = MakeImageFolder("frame-source-broken", 2);
  WriteText(broken / "img1.png", "garbage");
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenImageFolderSource(broken.string(), ""); }),
                    {(broken / "img1.png").string(), "cannot be decoded"});
}

}  // namespace
}  // namespace lslam
