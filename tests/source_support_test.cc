#include "latentslam/io/source_support.h"

#include <gtest/gtest.h>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {

TEST(SourceSupportTest, MedianRateIgnoresOneLongGap) {
  EXPECT_NEAR(MedianRate({0.0, 0.1, 0.2, 5.0, 5.1}, 7), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(MedianRate({3.0}, 7), 7.0);
  EXPECT_THROW(CheckRate(0.0, "video"), std::invalid_argument);
  EXPECT_NO_THROW(CheckRate(30.0, "video"));
}

TEST(SourceSupportTest, ToRgbSwapsChannelsAndReusesTheBuffer) {
  cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat rgb(2, 3, CV_8UC3);
  const uchar* buffer = rgb.data;
  ToRgb(bgr, rgb);
  EXPECT_EQ(rgb.data, buffer);
  EXPECT_EQ(rgb.at<cv::Vec3b>(1, 2), cv::Vec3b(30, 20, 10));
  cv::Mat gray(2, 3, CV_8UC1, cv::Scalar(77));
  ToRgb(gray, rgb);
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(77, 77, 77));
}

TEST(SourceSupportTest, SplitCsvTrimsParts) {
  EXPECT_EQ(SplitCsv(" a, b ,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(Trim("  x y \r"), "x y");
}

}  // namespace
}  // namespace lslam
