#include "latentslam/synth/preview.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "flight_fixtures.h"

namespace lslam::synth {
namespace {

// Pixels that differ from white in `img`.
int InkPixels(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) n += img.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255);
  }
  return n;
}

TEST(PreviewTest, PlanIsAReadablePngWithRoomForTheLegend) {
  const auto dir = lslam::testing::TestDir("preview-plan");
  const Scene scene = BuildScene(LayoutOptions{}, 7);
  std::vector<Eigen::Vector2f> gt, odo;
  for (int i = 0; i < 200; ++i) {
    const float a = 0.05f * float(i);
    gt.emplace_back(scene.hall.x() / 2 + 2 * std::cos(a), scene.hall.y() / 2 + 2 * std::sin(a));
    const Eigen::Vector2f from = gt[i < 120 ? 0 : 120];  // the odometry resets at frame 120
    odo.push_back(gt.back() - from);
  }
  WritePlan(dir / "route.png", scene, gt, odo);
  const cv::Mat img = cv::imread((dir / "route.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // The hall (plus 1 m around) at about 30 px per metre, and the legend column on the right.
  EXPECT_GE(img.cols, int((scene.hall.x() + 2) * 30) + 150);
  EXPECT_GE(img.rows, int((scene.hall.y() + 2) * 30));
  EXPECT_GT(InkPixels(img), 1000);
}

TEST(PreviewTest, ContactSheetHasFourFramesPerRow) {
  const auto dir = lslam::testing::TestDir("preview-sheet");
  std::vector<SampledFrame> frames(6);
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i].index = int(i) * 10;
    frames[i].rgb.assign(32 * 24 * 3, uint8_t(40 * i));
  }
  WriteContactSheet(dir / "sheet.png", frames, 32, 24);
  const cv::Mat img = cv::imread((dir / "sheet.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 4 * (32 * 3 + 4));  // frames under 120 px wide are shown 3x
  EXPECT_EQ(img.rows, 2 * (24 * 3 + 4));
}

}  // namespace
}  // namespace lslam::synth
