#include "latentslam/ros/frame_intake.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <spdlog/spdlog.h>

#include "latentslam/ros/conversions.h"
#include "latentslam/util/errors.h"

namespace lslam::ros1 {

FrameIntake::FrameIntake(const FrameIntakeOptions& options)
    : options_(options),
      history_s_(2 * options.queue_s + options.sync_tolerance_s),
      sync_({options.sync_tolerance_s, options.queue_s, history_s_}) {}

uint32_t FrameIntake::QueueLength(double seconds, double rate_hz) {
  return uint32_t(std::clamp(std::ceil(seconds * rate_hz), 1.0, 1e6));
}

int64_t FrameIntake::SeqGaps::Count(uint32_t header_seq) {
  const int64_t seq = header_seq;
  const int64_t gaps = last >= 0 && seq > last + 1 ? seq - last - 1 : 0;
  if (seq > 0 || last >= 0) last = seq;
  return gaps;
}

void FrameIntake::Queue(const std_msgs::Header& header, std::function<cv::Mat()> decode) {
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.missed += image_seq_.Count(header.seq);
  images_.push_back({header.stamp.toSec(), std::move(decode), command_});
  const int64_t before = stats_.dropped_behind;
  while (images_.size() > 1 && images_.back().stamp - images_.front().stamp > options_.queue_s) {
    images_.pop_front();
    ++stats_.dropped_behind;
  }
  // The first drop, then every 100th: the mapper is slower than the camera.
  if (stats_.dropped_behind > before && (before == 0 || stats_.dropped_behind / 100 > before / 100)) {
    spdlog::warn("{} images dropped on {}: the mapper fell more than {} s behind", stats_.dropped_behind,
                 options_.image_topic, options_.queue_s);
  }
  arrived_.notify_one();
}

void FrameIntake::OnImage(const sensor_msgs::ImageConstPtr& image) {
  Queue(image->header, [image, topic = options_.image_topic] { return ImageToRgb(*image, topic); });
}

void FrameIntake::OnCompressedImage(const sensor_msgs::CompressedImageConstPtr& image) {
  Queue(image->header, [image, topic = options_.image_topic] { return CompressedToRgb(*image, topic); });
}

void FrameIntake::OnOdometry(const nav_msgs::OdometryConstPtr& odometry) {
  const double stamp = odometry->header.stamp.toSec();
  const Eigen::Vector4f pose = OdometryPose(*odometry);
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.missed_odometry += odometry_seq_.Count(odometry->header.seq);
  odometry_.emplace_back(stamp, pose);
  // Bounded as the sync's own history is (the mapper takes it all at its next frame).
  while (odometry_.size() > 1 && odometry_.front().first < stamp - history_s_) odometry_.pop_front();
  arrived_.notify_one();
}

void FrameIntake::OnCommand(const std_msgs::Float32MultiArrayConstPtr& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (options_.command_size > 0 && command->data.size() != options_.command_size) {
    ++stats_.dropped_commands;
    spdlog::warn("dropped a command of {} values on {}: the model takes {}", command->data.size(),
                 options_.commands_topic, options_.command_size);
    return;
  }
  command_.assign(command->data.begin(), command->data.end());
}

std::vector<Frame> FrameIntake::Drain(bool flush) {
  std::deque<Pending> images;
  std::deque<std::pair<double, Eigen::Vector4f>> odometry;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    images.swap(images_);
    odometry.swap(odometry_);
  }
  // Odometry first: an image is decided once odometry stamped at or after it is in.
  for (const auto& [stamp, pose] : odometry) {
    if (!sync_.AddOdometry(stamp, pose)) spdlog::debug("dropped stale odometry stamped {:.3f}", stamp);
  }
  for (Pending& p : images) {
    Frame f;
    f.timestamp = p.stamp;
    f.action = std::move(p.action);
    try {
      f.rgb = p.decode();
    } catch (const DataError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.undecodable;
      spdlog::warn("dropped an image: {}", e.what());
      continue;
    }
    if (!sync_.AddImage(std::move(f))) spdlog::debug("dropped a stale image stamped {:.3f}", p.stamp);
  }
  return flush ? sync_.Flush() : sync_.Ready();
}

std::vector<Frame> FrameIntake::Take(double wait_s) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (images_.empty() && odometry_.empty()) arrived_.wait_for(lock, std::chrono::duration<double>(wait_s));
  }
  return Drain(false);
}

std::vector<Frame> FrameIntake::Flush() { return Drain(true); }

FrameIntakeStats FrameIntake::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  FrameIntakeStats s = stats_;
  s.sync = sync_.stats();
  return s;
}

}  // namespace lslam::ros1
