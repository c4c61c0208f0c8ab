#include "latentslam/util/png_file.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "flight_fixtures.h"

namespace lslam {
namespace {

TEST(PngFileTest, WritesAPngThatDecodesToTheSameImage) {
  const auto dir = testing::TestDir("png");
  cv::Mat img(30, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  img.at<cv::Vec3b>(5, 7) = {200, 100, 50};
  WritePngAtomically(dir / "f.png", img);
  const cv::Mat back = cv::imread((dir / "f.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(img, back, cv::NORM_INF), 0.0);
}

TEST(PngFileTest, UnwritablePathNamesIt) {
  const auto dir = testing::TestDir("png-fail");
  const auto target = dir / "no" / "f.png";
  const std::string msg =
      testing::ErrorOf<std::runtime_error>([&] { WritePngAtomically(target, cv::Mat(2, 2, CV_8UC3)); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
}

}  // namespace
}  // namespace lslam
