#include "latentslam/source/frame_buffer.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

TEST(FrameBufferTest, ToRgbSwapsChannelsAndReusesTheBuffer) {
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

TEST(FrameBufferTest, ClearExtrasForgetsWhatTheLastFrameKnew) {
  Frame f;
  f.odometry = Eigen::Vector4f(1, 2, 0, 3);
  f.action = {0.5f};
  ClearExtras(f);
  EXPECT_FALSE(f.odometry.has_value());
  EXPECT_TRUE(f.action.empty());
}

}  // namespace
}  // namespace lslam
