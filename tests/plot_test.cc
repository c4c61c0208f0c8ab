#include "latentslam/util/plot.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>

#include "flight_fixtures.h"

namespace lslam::plot {
namespace {

void ExpectTicks(double lo, double hi, const std::vector<double>& expected) {
  const std::vector<double> ticks = NiceTicks(lo, hi);
  ASSERT_EQ(ticks.size(), expected.size()) << lo << ".." << hi;
  for (size_t i = 0; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i], expected[i], 1e-9) << lo << ".." << hi;
}

TEST(PlotTest, NiceTicksAreOneTwoFiveTimesAPowerOfTen) {
  ExpectTicks(0, 1, {0, 0.2, 0.4, 0.6, 0.8, 1.0});
  ExpectTicks(0, 41170, {0, 10000, 20000, 30000, 40000});
  ExpectTicks(-3.3, 7.1, {-2, 0, 2, 4, 6});
  ExpectTicks(0.013, 0.048, {0.02, 0.03, 0.04});
  ExpectTicks(120, 180, {120, 130, 140, 150, 160, 170, 180});
}

TEST(PlotTest, TickLabelsHaveNoExponent) {
  std::vector<std::string> labels;
  for (const double t : NiceTicks(0, 41170)) labels.push_back(TickLabel(t, 10000));
  EXPECT_EQ(labels, (std::vector<std::string>{"0", "10k", "20k", "30k", "40k"}));
  EXPECT_EQ(TickLabel(41170, 10), "41170");
  EXPECT_EQ(TickLabel(0.6000000001, 0.2), "0.6");
  EXPECT_EQ(TickLabel(0.045, 0.005), "0.045");
  EXPECT_EQ(TickLabel(-1e-17, 0.2), "0");
  EXPECT_EQ(TickLabel(2500000, 500000), "2500k");
  EXPECT_EQ(TickLabel(3e6, 1e6), "3M");
}

TEST(PlotTest, AxesMapDataCornersToTheRectangleWithYUp) {
  Axes axes({100, 50, 400, 200});
  axes.SetLimits(-1, 3, 10, 20);
  const Point bottom_left = axes.ToPixel({-1, 10}), top_right = axes.ToPixel({3, 20}), mid = axes.ToPixel({1, 15});
  EXPECT_DOUBLE_EQ(bottom_left.x, 100);
  EXPECT_DOUBLE_EQ(bottom_left.y, 250);
  EXPECT_DOUBLE_EQ(top_right.x, 500);
  EXPECT_DOUBLE_EQ(top_right.y, 50);
  EXPECT_DOUBLE_EQ(mid.x, 300);
  EXPECT_DOUBLE_EQ(mid.y, 150);
}

TEST(PlotTest, AutomaticLimitsRoundOutToTicks) {
  Axes axes({0, 0, 300, 200});
  axes.Line(std::vector<double>{0, 30, 97}, std::vector<double>{0.13, 0.91, 0.5}, kBlue);
  const Axes::Limits l = axes.Resolved();
  EXPECT_DOUBLE_EQ(l.x0, 0);
  EXPECT_NEAR(l.x1, 100, 1e-9);
  EXPECT_NEAR(l.y0, 0, 1e-9);
  EXPECT_NEAR(l.y1, 1, 1e-9);
}

TEST(PlotTest, EqualAspectKeepsMetresSquareAndPicksAScaleBar) {
  Axes axes({0, 0, 400, 200});
  axes.SetEqualAspect(true).SetLimits(0, 10, 0, 10);  // a square map in a wide area
  const Axes::Limits l = axes.Resolved();
  EXPECT_NEAR((l.x1 - l.x0) / 400, (l.y1 - l.y0) / 200, 1e-12);
  EXPECT_NEAR(l.y1 - l.y0, 10, 1e-9);
  EXPECT_NEAR(0.5 * (l.x0 + l.x1), 5, 1e-9);
  EXPECT_DOUBLE_EQ(ScaleBarLength(4), 1);
  EXPECT_DOUBLE_EQ(ScaleBarLength(9), 2);
  EXPECT_DOUBLE_EQ(ScaleBarLength(20), 5);
  EXPECT_DOUBLE_EQ(ScaleBarLength(45), 10);
  EXPECT_DOUBLE_EQ(ScaleBarLength(l.x1 - l.x0), 5);  // 20 m visible
}

TEST(PlotTest, SavedFigureIsAPngWithTheLineDrawn) {
  const auto dir = lslam::testing::TestDir("plot");
  Figure fig(640, 480);
  fig.SetTitle("a title");
  Axes& axes = fig.AddAxes(DataArea({0, 20, 640, 460}));
  axes.SetLimits(0, 1, 0, 1).SetGrid(true).SetXLabel("recall").SetYLabel("precision");
  axes.Line(std::vector<double>{0, 1}, std::vector<double>{0.5, 0.5}, kRed, 3, "half");
  fig.Save(dir / "f.png");

  std::ifstream in(dir / "f.png", std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  const cv::Mat img = cv::imread((dir / "f.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  // The middle of the line, in red (BGR), where y = 0.5 maps.
  const Point mid = axes.ToPixel({0.5, 0.5});
  const cv::Vec3b px = img.at<cv::Vec3b>(int(std::lround(mid.y)), int(std::lround(mid.x)));
  EXPECT_GT(px[2], 150);
  EXPECT_LT(px[1], 120);
  // A point well off the line inside the data area is background (white or grid grey).
  const Point off = axes.ToPixel({0.55, 0.15});
  EXPECT_GT(img.at<cv::Vec3b>(int(off.y), int(off.x))[1], 200);
}

}  // namespace
}  // namespace lslam::plot
