#include "latentslam/source/capture_source.h"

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

const std::string kDroneClip = kReal + "/drone-clip/dataset_drone.mp4";
const cv::Rect kDroneCrop(160, 174, 291, 218);

TEST(CaptureSourceTest, DroneClipWithCropGivesRgbFrames) {
  LSLAM_SKIP_UNLESS_EXISTS(kDroneClip);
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

TEST(CaptureSourceTest, CropOutsideTheVideoFrameIsAConfigError) {
  LSLAM_SKIP_UNLESS_EXISTS(kDroneClip);
  const std::string m = ErrorOf<ConfigError>([&] { OpenVideoSource(kDroneClip, cv::Rect(1200, 900, 291, 218)); });
  ExpectOneLineWith(m, {kDroneClip, "--crop 1200,900,291,218", "1280x960"});
}

TEST(CaptureSourceTest, NonVideoFilesAreDataErrors) {
  const fs::path dir = testing::TestDir("frame-source-notvideo");
  const fs::path text = dir / "notes.mp4";
  std::ofstream(text) << "this is not a video\n";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenVideoSource(text.string(), std::nullopt); }),
                    {text.string(), "cannot be opened"});
  const fs::path missing = dir / "missing.mp4";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenVideoSource(missing.string(), std::nullopt); }),
                    {missing.string(), "no such file"});
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenVideoSource(dir.string(), std::nullopt); }), {dir.string(), "folder"});
}

// Frames larger than a flight's (4096 pixels a side) are refused, as images are.
TEST(CaptureSourceTest, VideosLargerThanFramesMayBeAreDataErrors) {
  const fs::path video = testing::TestDir("frame-source-wide-video") / "wide.avi";
  cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(4104, 16));
  ASSERT_TRUE(writer.isOpened());
  for (int i = 0; i < 3; ++i) writer.write(cv::Mat(16, 4104, CV_8UC3, cv::Scalar(10 * i, 20, 30)));
  writer.release();
  ExpectOneLineWith(
      ErrorOf<DataError>([&] { OpenVideoSource(video.string(), std::nullopt); }),
      {video.string() + ": frames of 4104x16 pixels, more than the 4096 pixels a side that frames may have"});
}

TEST(CaptureSourceTest, CameraThatCannotBeOpenedIsADataError) {
  ExpectOneLineWith(ErrorOf<DataError>([] { OpenCameraSource(-1, std::nullopt); }), {"camera -1", "cannot be opened"});
}

TEST(CaptureSourceTest, ParsesCrop) {
  EXPECT_EQ(ParseCrop("160,174,291,218"), cv::Rect(160, 174, 291, 218));
  EXPECT_EQ(ParseCrop(" 0, 0, 1, 2 "), cv::Rect(0, 0, 1, 2));
  for (const std::string bad :
       {"", "1,2,3", "1,2,3,4,5", "a,b,c,d", "1.5,2,3,4", "-1,0,10,10", "0,0,0,10", "0,0,10,-3"}) {
    ExpectOneLineWith(ErrorOf<ConfigError>([&] { ParseCrop(bad); }), {"--crop " + bad, "x,y,w,h"});
  }
}
}  // namespace
}  // namespace lslam
