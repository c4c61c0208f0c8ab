// ROS 1 messages to and from the runtime's types, for lslam-ros: camera images to RGB frames
// (decoded directly: rgb8, bgr8, rgba8, bgra8, mono8, and compressed JPEG or PNG), odometry to
// the flight format's (x, y, z, yaw), the map pose to a stamped pose, and the map -> odom
// transform that puts the odometry frame where the map says the platform is.
#pragma once

#include <string>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "latentslam/slam/motion.h"

namespace lslam::ros1 {

// Throws DataError naming `topic` and the problem (an unsupported encoding, a short buffer).
cv::Mat ImageToRgb(const sensor_msgs::Image& image, const std::string& topic);
cv::Mat CompressedToRgb(const sensor_msgs::CompressedImage& image, const std::string& topic);

// x, y, z and the yaw of the orientation (rotation about z, counter-clockwise from +x).
Eigen::Vector4f XyzYaw(const geometry_msgs::Pose& pose);
Eigen::Vector4f OdometryPose(const nav_msgs::Odometry& odometry);

geometry_msgs::PoseStamped MapPose(const Pose2& pose, double z, const std_msgs::Header& header);

// map -> odom such that map -> odom -> base equals the map pose, given odom -> base (planar).
geometry_msgs::TransformStamped MapToOdom(const Pose2& map_pose, const Eigen::Vector4f& odometry,
                                          const std_msgs::Header& header, const std::string& odom_frame);

}  // namespace lslam::ros1
