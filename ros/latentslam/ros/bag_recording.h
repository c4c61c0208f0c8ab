// A ROS 1 bag (read by import/rosbag_file.h) as a recording for lslam-import: the camera's
// sensor_msgs/Image or CompressedImage messages as frames, nav_msgs/Odometry or
// geometry_msgs/PoseStamped messages as odometry and (optionally) ground truth, each stamped by
// its message header. Times are seconds since the first image's stamp.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "latentslam/import/rosbag_file.h"
#include "latentslam/import/timed_tracks.h"
#include "latentslam/slam/frame_source.h"

namespace lslam::ros1 {

struct BagTopics {
  std::string image;        // required
  std::string odometry;     // required
  std::string groundtruth;  // optional ("")
};

// Every topic of the bag as "topic (type, N messages)", comma-separated.
std::string DescribeTopics(const RosBagFile& bag);

struct BagRecording {
  std::unique_ptr<FrameSource> frames;
  TimedTracks tracks;
};

// Throws ConfigError naming the flag (--image-topic, --odom-topic, --groundtruth-topic) when a
// topic is not given, listing the bag's topics; DataError naming the bag, the topic and the flag
// when it is not in the bag (listing them) or of another type, when a message's definition
// (md5sum) differs from this build's, or when a message cannot be decoded.
BagRecording OpenBagRecording(const std::filesystem::path& bag, const BagTopics& topics);

// Only the camera of a bag (for lslam-import px4 --bag), times in seconds since its first stamp;
// the same errors for the topic.
std::unique_ptr<FrameSource> OpenBagImages(const std::filesystem::path& bag, const std::string& topic);

}  // namespace lslam::ros1
