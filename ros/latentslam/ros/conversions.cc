#include "latentslam/ros/conversions.h"

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "latentslam/util/errors.h"

namespace lslam::ros1 {
namespace {

geometry_msgs::Quaternion Yaw(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

}  // namespace

cv::Mat ImageToRgb(const sensor_msgs::Image& m, const std::string& topic) {
  int channels = 0, conversion = -1;
  if (m.encoding == "rgb8")
    channels = 3;
  else if (m.encoding == "bgr8")
    channels = 3, conversion = cv::COLOR_BGR2RGB;
  else if (m.encoding == "rgba8")
    channels = 4, conversion = cv::COLOR_RGBA2RGB;
  else if (m.encoding == "bgra8")
    channels = 4, conversion = cv::COLOR_BGRA2RGB;
  else if (m.encoding == "mono8")
    channels = 1, conversion = cv::COLOR_GRAY2RGB;
  else
    throw DataError(topic + ": encoding '" + m.encoding + "' is not supported (rgb8, bgr8, rgba8, bgra8, mono8)");
  if (m.width == 0 || m.height == 0 || m.step < m.width * unsigned(channels) ||
      m.data.size() < size_t(m.step) * m.height) {
    throw DataError(topic + ": a " + std::to_string(m.width) + "x" + std::to_string(m.height) + " " + m.encoding +
                    " image with step " + std::to_string(m.step) + " needs more than its " +
                    std::to_string(m.data.size()) + " bytes");
  }
  const cv::Mat view(int(m.height), int(m.width), CV_8UC(channels), const_cast<uint8_t*>(m.data.data()), m.step);
  cv::Mat rgb;
  if (conversion < 0)
    rgb = view.clone();
  else
    cv::cvtColor(view, rgb, conversion);
  return rgb;
}

cv::Mat CompressedToRgb(const sensor_msgs::CompressedImage& m, const std::string& topic) {
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(m.data, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    bgr.release();
  }
  if (bgr.empty()) throw DataError(topic + ": a " + m.format + " image that does not decode");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

Eigen::Vector4f XyzYaw(const geometry_msgs::Pose& pose) {
  const auto& q = pose.orientation;
  const double yaw = std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  const auto& p = pose.position;
  return {float(p.x), float(p.y), float(p.z), float(yaw)};
}

Eigen::Vector4f OdometryPose(const nav_msgs::Odometry& o) { return XyzYaw(o.pose.pose); }

geometry_msgs::PoseStamped MapPose(const Pose2& pose, double z, const std_msgs::Header& header) {
  geometry_msgs::PoseStamped m;
  m.header = header;
  m.pose.position.x = pose.x;
  m.pose.position.y = pose.y;
  m.pose.position.z = z;
  m.pose.orientation = Yaw(pose.yaw);
  return m;
}

geometry_msgs::TransformStamped MapToOdom(const Pose2& map_pose, const Eigen::Vector4f& odometry,
                                          const std_msgs::Header& header, const std::string& odom_frame) {
  // map_T_odom = map_T_base * inverse(odom_T_base), in the plane.
  const Pose2 odom{odometry[0], odometry[1], odometry[3]};
  const Motion base_to_odom = Inverse(Between(Pose2{}, odom));
  const Pose2 t = Apply(map_pose, base_to_odom);
  geometry_msgs::TransformStamped m;
  m.header = header;
  m.child_frame_id = odom_frame;
  m.transform.translation.x = t.x;
  m.transform.translation.y = t.y;
  m.transform.rotation = Yaw(t.yaw);
  return m;
}

}  // namespace lslam::ros1
