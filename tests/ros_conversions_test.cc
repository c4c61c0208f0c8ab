// The ROS 1 message conversions and markers of lslam-ros (no ROS master needed).
#include "latentslam/ros/conversions.h"
#include "latentslam/ros/map_markers.h"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::ros1 {
namespace {

sensor_msgs::Image Image2x1(const std::string& encoding, int channels) {
  sensor_msgs::Image m;
  m.width = 2;
  m.height = 1;
  m.encoding = encoding;
  m.step = uint32_t(2 * channels + 2);  // padded rows
  m.data.assign(m.step, 0);
  for (int c = 0; c < channels; ++c) m.data[size_t(c)] = uint8_t(10 + c);  // first pixel 10, 11, 12[, 13]
  return m;
}

TEST(RosConversionsTest, ImagesBecomeRgbWhateverTheirEncoding) {
  const cv::Vec3b rgb = ImageToRgb(Image2x1("rgb8", 3), "/cam").at<cv::Vec3b>(0, 0);
  EXPECT_EQ(rgb, cv::Vec3b(10, 11, 12));
  const cv::Vec3b bgr = ImageToRgb(Image2x1("bgr8", 3), "/cam").at<cv::Vec3b>(0, 0);
  EXPECT_EQ(bgr, cv::Vec3b(12, 11, 10));
  const cv::Vec3b bgra = ImageToRgb(Image2x1("bgra8", 4), "/cam").at<cv::Vec3b>(0, 0);
  EXPECT_EQ(bgra, cv::Vec3b(12, 11, 10));
  const cv::Vec3b mono = ImageToRgb(Image2x1("mono8", 1), "/cam").at<cv::Vec3b>(0, 0);
  EXPECT_EQ(mono, cv::Vec3b(10, 10, 10));
  EXPECT_EQ(ImageToRgb(Image2x1("rgb8", 3), "/cam").size(), cv::Size(2, 1));
}

TEST(RosConversionsTest, CompressedImagesDecodeToRgb) {
  cv::Mat bgr(1, 2, CV_8UC3, cv::Scalar(30, 20, 10));  // blue 30, green 20, red 10
  sensor_msgs::CompressedImage m;
  m.format = "png";
  cv::imencode(".png", bgr, m.data);
  const cv::Mat rgb = CompressedToRgb(m, "/cam/compressed");
  ASSERT_EQ(rgb.size(), cv::Size(2, 1));
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 1), cv::Vec3b(10, 20, 30));
}

TEST(RosConversionsTest, BadImagesNameTheTopicAndTheProblem) {
  std::string msg = testing::ErrorOf<DataError>([] { ImageToRgb(Image2x1("yuv422", 2), "/cam"); });
  testing::ExpectOneLineWith(msg, {"/cam", "yuv422", "not supported"});
  sensor_msgs::Image short_image = Image2x1("rgb8", 3);
  short_image.data.resize(3);
  msg = testing::ErrorOf<DataError>([&] { ImageToRgb(short_image, "/cam"); });
  testing::ExpectOneLineWith(msg, {"/cam", "3 bytes"});
  sensor_msgs::CompressedImage junk;
  junk.format = "jpeg";
  junk.data = {1, 2, 3};
  msg = testing::ErrorOf<DataError>([&] { CompressedToRgb(junk, "/cam/compressed"); });
  testing::ExpectOneLineWith(msg, {"/cam/compressed", "does not decode"});
}

// map -> odom composed with odom -> base must give the map pose.
TEST(RosConversionsTest, MapToOdomPutsTheOdometryFrameWhereTheMapSays) {
  nav_msgs::Odometry o;
  o.pose.pose.position.x = 3;
  o.pose.pose.position.y = -1;
  o.pose.pose.position.z = 1.2;
  o.pose.pose.orientation.z = std::sin(0.7 / 2);
  o.pose.pose.orientation.w = std::cos(0.7 / 2);
  const Eigen::Vector4f odom = OdometryPose(o);
  EXPECT_NEAR(odom[3], 0.7, 1e-6);
  EXPECT_FLOAT_EQ(odom[2], 1.2f);
  const Pose2 map_pose{10, 5, -0.4};
  std_msgs::Header h;
  h.frame_id = "map";
  const auto t = MapToOdom(map_pose, odom, h, "odom");
  EXPECT_EQ(t.child_frame_id, "odom");
  const double yaw = 2 * std::atan2(t.transform.rotation.z, t.transform.rotation.w);
  const Pose2 composed =
      Apply({t.transform.translation.x, t.transform.translation.y, yaw}, Between(Pose2{}, {3, -1, 0.7}));
  EXPECT_NEAR(composed.x, 10, 1e-5);
  EXPECT_NEAR(composed.y, 5, 1e-5);
  EXPECT_NEAR(WrapAngle(composed.yaw + 0.4), 0, 1e-5);
  const auto p = MapPose(map_pose, 1.2, h);
  EXPECT_EQ(p.header.frame_id, "map");
  EXPECT_NEAR(2 * std::atan2(p.pose.orientation.z, p.pose.orientation.w), -0.4, 1e-9);
}

// Every experience is a point; links to a new experience and links back (closures) are split.
TEST(RosConversionsTest, MarkersShowExperiencesLinksAndClosures) {
  ExperienceMapOptions options;
  options.gate.closure_gate_m = 0;
  options.closure_min_loop_m = 0;
  ExperienceMap map(options, PoseCellGrid{});
  auto cells = [](double x) { return PoseCellPosition{10 + x, 10, 0}; };
  map.Step({}, 0, cells(0));
  map.Step({1, 0, 0}, 1, cells(1));
  map.Step({1, 0, 0}, 2, cells(2));
  map.Step({-2, 0, 0}, 0, cells(0.2));  // back at the first: a closure 2 -> 0
  const auto a = MapMarkers(map, "map", ::ros::Time(5.0));
  ASSERT_EQ(a.markers.size(), 3u);
  EXPECT_EQ(a.markers[0].points.size(), 3u);
  EXPECT_EQ(a.markers[1].points.size(), 4u) << "0 -> 1 and 1 -> 2, two points each";
  EXPECT_EQ(a.markers[2].points.size(), 2u) << "the closure 2 -> 0";
  EXPECT_EQ(a.markers[2].ns, "loop_closures");
  EXPECT_EQ(a.markers[0].header.frame_id, "map");
}

}  // namespace
}  // namespace lslam::ros1
