#include "latentslam/io/map_figure.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

namespace lslam {
namespace {
namespace fs = std::filesystem;

MapFigure Square() {
  MapFigure f;
  f.note = "4 experiences";
  for (int i = 0; i < 40; ++i) {
    const double s = i % 10 * 0.1;
    const Eigen::Vector2d p = i < 10   ? Eigen::Vector2d(s, 0)
                              : i < 20 ? Eigen::Vector2d(1, s)
                              : i < 30 ? Eigen::Vector2d(1 - s, 1)
                                       : Eigen::Vector2d(0, 1 - s);
    f.truth.push_back(p);
    f.raw.push_back(p * 1.1);
    f.experience_of_frame.push_back(i / 10);
  }
  f.experiences = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  f.links = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  f.loop_frames = {39};
  f.reset_frames = {20};
  return f;
}

// Three panels, 460 px each, side by side: a PNG that decodes to 1380 x 612 with ink in each third.
TEST(MapFigureTest, DrawsThreePanelsIntoAPng) {
  const fs::path png = fs::path(testing::TempDir()) / "map_figure_test.png";
  WriteMapFigure(Square(), png);
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 3 * 460);
  EXPECT_EQ(img.rows, 560 + 52);
  for (int i = 0; i < 3; ++i) {
    const cv::Mat third = img(cv::Rect(i * 460, 40, 460, 500));
    EXPECT_GT(cv::countNonZero(third < 128), 100) << "panel " << i << " is blank";
  }
  fs::remove(png);
}

// A run without ground truth or odometry (a camera alone) still gets its figure.
TEST(MapFigureTest, ARunWithoutTracksStillGetsAFigure) {
  MapFigure f = Square();
  f.truth.clear();
  f.raw.clear();
  const fs::path png = fs::path(testing::TempDir()) / "map_figure_empty.png";
  WriteMapFigure(f, png);
  EXPECT_FALSE(cv::imread(png.string()).empty());
  fs::remove(png);
}

}  // namespace
}  // namespace lslam
