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
using testing::ErrorOf;
using testing::ExpectOneLineWith;

const std::string kReal = testing::RealDataDir();


TEST(ImageFolderSourceTest, CorridorFolderGives111Frames) {
  const std::string dir = kReal + "/corridor/ref";
  LSLAM_SKIP_UNLESS_EXISTS(dir);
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

TEST(ImageFolderSourceTest, ImageFolderInNaturalOrderWithOdometry) {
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
TEST(ImageFolderSourceTest, ImageFolderWithVelocityOdometry) {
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

TEST(ImageFolderSourceTest, BadOdometryCsvsNameFileLineAndColumn) {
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

TEST(ImageFolderSourceTest, BadImageFoldersAreDataErrors) {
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

  // One broken midway is an error when it is reached, not a repeat of the frame before.
  const fs::path midway = MakeImageFolder("frame-source-broken-midway", 3);
  WriteText(midway / "img2.png", "garbage");
  auto s = OpenImageFolderSource(midway.string(), "");
  ASSERT_TRUE(s->Next(frame));
  ExpectOneLineWith(ErrorOf<DataError>([&] { s->Next(frame); }), {(midway / "img2.png").string(), "cannot be decoded"});
}
}  // namespace
}  // namespace lslam
