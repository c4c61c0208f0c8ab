// Pairing a live camera with odometry by time stamp (the ROS node, lslam-ros): images and
// odometry arrive on separate streams, and each image is mapped with the odometry nearest to it
// in time, within a tolerance. An image waits until that is decided (odometry stamped at or
// after it has arrived, or the image is max_wait_s older than the newest one); odometry stamps
// only grow, so nothing that arrives later can be nearer. Stamps that repeat or go backwards
// are counted and dropped, never processed out of order.
#pragma once

#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "latentslam/slam/frame_source.h"

namespace lslam {

struct StampSyncOptions {
  double tolerance_s = 0.05;  // the farthest odometry an image may be paired with
  double max_wait_s = 0.5;    // an image older than the newest by this is decided with what there is
  double history_s = 10.0;    // odometry older than the newest by more is forgotten (memory bound)
};

struct StampSyncStats {
  int64_t images = 0;          // received
  int64_t paired = 0;          // handed out with odometry
  int64_t stale_images = 0;    // dropped: stamp not after the previous image's
  int64_t stale_odometry = 0;  // dropped: stamp not after the previous odometry's
  int64_t unpaired = 0;        // dropped: no odometry within the tolerance
};

class StampSync {
 public:
  explicit StampSync(const StampSyncOptions& options);

  // false when the stamp is stale (the message is dropped and counted).
  bool AddOdometry(double stamp_s, const Eigen::Vector4f& pose);
  // `frame.timestamp` is the stamp; `frame.rgb` must not be reused by the caller.
  bool AddImage(Frame frame);
  // The images decided since the last call, oldest first, each with its odometry.
  std::vector<Frame> Ready();
  // Decides every waiting image with the odometry there is (the streams ended).
  std::vector<Frame> Flush();

  const StampSyncStats& stats() const { return stats_; }
  size_t waiting() const { return images_.size(); }

 private:
  // Pairs the oldest waiting image (or drops it as unpaired) and appends it to `out`.
  void Decide(std::vector<Frame>& out);

  StampSyncOptions options_;
  StampSyncStats stats_;
  std::deque<Frame> images_;
  std::deque<std::pair<double, Eigen::Vector4f>> odometry_;
  double last_image_ = -1e300, last_odometry_ = -1e300;
};

}  // namespace lslam
