// What lslam-ros receives, made into frames for the mapping thread. Messages arrive on a thread
// of their own (the node's receive spinner), where they are only queued, so a busy mapper never
// holds up the odometry stream; the mapping thread takes what has been decided, decoding the
// images there. Both queues are bounded by time, not by a message count: the images of the last
// `queue_s` seconds of stamps wait for the mapper (older ones are dropped and counted) and for
// their odometry, and the odometry is kept long enough to pair every image that can still be
// waiting. Images and odometry missing
// upstream (gaps in a stream's header.seq: lost by the network, the subscriber queue or the
// publisher) are counted too.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32MultiArray.h>

#include "latentslam/slam/frame_source.h"
#include "latentslam/slam/stamp_sync.h"

namespace lslam::ros1 {

struct FrameIntakeOptions {
  // The stamp span of the images held while the mapper is busy, and how long (in image stamps)
  // an image waits for odometry stamped at or after it: the two streams come over connections
  // of their own, and played faster than real time the odometry can lag by many stamp seconds.
  double queue_s = 2.0;
  double sync_tolerance_s = 0.05;           // the farthest odometry an image is paired with
  size_t command_size = 0;                  // commands must have this many values (0: any)
  std::string image_topic, commands_topic;  // named in warnings
};

struct FrameIntakeStats {
  int64_t missed = 0;            // images never received: gaps in header.seq
  int64_t missed_odometry = 0;   // odometry never received: gaps in header.seq
  int64_t dropped_behind = 0;    // dropped: more than queue_s of images waited for the mapper
  int64_t undecodable = 0;       // dropped: the image could not be decoded
  int64_t dropped_commands = 0;  // commands of the wrong size
  StampSyncStats sync;           // received images, stale stamps, images without odometry
};

class FrameIntake {
 public:
  explicit FrameIntake(const FrameIntakeOptions& options);

  // Any thread; cheap (queueing only).
  void OnImage(const sensor_msgs::ImageConstPtr& image);
  void OnCompressedImage(const sensor_msgs::CompressedImageConstPtr& image);
  void OnOdometry(const nav_msgs::OdometryConstPtr& odometry);
  void OnCommand(const std_msgs::Float32MultiArrayConstPtr& command);

  // The mapping thread only. Waits up to `wait_s` for a message when none is queued, then
  // returns the frames decided so far (decoded, each with its odometry), oldest first.
  std::vector<Frame> Take(double wait_s);
  // Every image still waiting, decided with the odometry there is (the streams ended).
  std::vector<Frame> Flush();

  // The mapping thread only.
  FrameIntakeStats stats() const;

  // A subscriber queue length that holds `seconds` of a stream published at `rate_hz`.
  static uint32_t QueueLength(double seconds, double rate_hz);

 private:
  // Messages skipped in a stream's header.seq since the previous one (0 throughout: the
  // publisher does not number them).
  struct SeqGaps {
    int64_t last = -1;
    int64_t Count(uint32_t seq);
  };
  struct Pending {
    double stamp = 0;
    std::function<cv::Mat()> decode;
    std::vector<float> action;
  };
  void Queue(const std_msgs::Header& header, std::function<cv::Mat()> decode);
  // Moves the queued messages into the stamp sync (decoding the images) and returns the frames
  // it decides; with `flush`, every waiting image is decided.
  std::vector<Frame> Drain(bool flush);

  const FrameIntakeOptions options_;
  // Odometry is kept this long behind the newest: the queued images' span ahead of the oldest
  // image that can still be decided, which waits up to queue_s more and pairs within the tolerance.
  const double history_s_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Pending> images_;
  std::deque<std::pair<double, Eigen::Vector4f>> odometry_;
  std::vector<float> command_;
  SeqGaps image_seq_, odometry_seq_;
  FrameIntakeStats stats_;  // under mutex_, but for .sync
  StampSync sync_;          // the mapping thread's
};

}  // namespace lslam::ros1
