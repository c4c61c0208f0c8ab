#include "latentslam/slam/stamp_sync.h"

#include <cmath>
#include <limits>

namespace lslam {

StampSync::StampSync(const StampSyncOptions& options) : options_(options) {}

bool StampSync::AddOdometry(double stamp_s, const Eigen::Vector4f& pose) {
  if (!(stamp_s > last_odometry_)) {
    ++stats_.stale_odometry;
    return false;
  }
  last_odometry_ = stamp_s;
  odometry_.emplace_back(stamp_s, pose);
  while (odometry_.size() > 1 && odometry_.front().first < stamp_s - options_.history_s) odometry_.pop_front();
  return true;
}

bool StampSync::AddImage(Frame frame) {
  ++stats_.images;
  if (!(frame.timestamp > last_image_)) {
    ++stats_.stale_images;
    return false;
  }
  last_image_ = frame.timestamp;
  images_.push_back(std::move(frame));
  return true;
}

void StampSync::Decide(std::vector<Frame>& out) {
  Frame f = std::move(images_.front());
  images_.pop_front();
  // Odometry too old for this image or any later one is not needed again.
  while (odometry_.size() > 1 && odometry_[1].first <= f.timestamp) odometry_.pop_front();
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector4f* pose = nullptr;
  for (const auto& [stamp, p] : odometry_) {
    const double dt = std::abs(stamp - f.timestamp);
    if (dt < best) {
      best = dt;
      pose = &p;
    }
    if (stamp > f.timestamp) break;
  }
  if (pose == nullptr || best > options_.tolerance_s) {
    ++stats_.unpaired;
    return;
  }
  f.odometry = *pose;
  ++stats_.paired;
  out.push_back(std::move(f));
}

std::vector<Frame> StampSync::Ready() {
  std::vector<Frame> out;
  while (!images_.empty() && (last_odometry_ >= images_.front().timestamp ||
                              last_image_ - images_.front().timestamp > options_.max_wait_s)) {
    Decide(out);
  }
  return out;
}

std::vector<Frame> StampSync::Flush() {
  std::vector<Frame> out;
  while (!images_.empty()) Decide(out);
  return out;
}

}  // namespace lslam
