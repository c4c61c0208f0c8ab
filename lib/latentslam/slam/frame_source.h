// Where the runtime's frames come from, behind one interface; the sources themselves (a flight
// file, a video, a folder of images, a live camera) are in source/. Every source hands out RGB
// frames (never BGR) with whatever else it knows about each frame.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace lslam {

struct Frame {
  int64_t index = 0;                           // 0, 1, 2, ...
  double timestamp = 0;                        // seconds
  cv::Mat rgb;                                 // CV_8UC3, RGB order (not BGR), continuous
  std::optional<Eigen::Vector4f> odometry;     // absolute x, y, z, yaw estimate, when known
  std::optional<Eigen::Vector3f> velocity;     // or body-frame velocity: forward, left (m/s), yaw rate (rad/s)
  std::vector<float> action;                   // the command at this frame (empty when unknown)
  std::optional<Eigen::VectorXf> groundtruth;  // x, y, z, yaw, ... when known
};

// A stream of frames. Next() fills `frame` in place and reuses its buffers: a frame.rgb the
// caller still shares may be overwritten by the next call, so clone() what must be kept.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual bool Next(Frame& frame) = 0;               // false at the end (and from then on)
  virtual double frame_rate_hz() const = 0;          // nominal, for --realtime pacing
  virtual int64_t frame_count() const { return 0; }  // frames in all, 0 when unknown (a camera)
  virtual std::vector<std::string> action_names() const { return {}; }
  virtual std::string label() const = 0;  // one line for logs
};

}  // namespace lslam
