// Where lslam-run's frames come from, behind one interface: a flight file, a video file, a folder
// of images (with an optional odometry CSV) or a live camera. Every source hands out RGB frames
// (never BGR) with whatever else it knows about each frame.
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
  int64_t index = 0;            // 0, 1, 2, ...
  double timestamp = 0;         // seconds
  cv::Mat rgb;                  // CV_8UC3, RGB order (not BGR), continuous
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
  virtual bool Next(Frame& frame) = 0;          // false at the end (and from then on)
  virtual double frame_rate_hz() const = 0;     // nominal, for --realtime pacing
  virtual std::vector<std::string> action_names() const { return {}; }
  virtual std::string describe() const = 0;     // one line for logs
};

// A flight file (docs/flight-format.md): frames, timestamps, actions, odometry and ground truth
// when the flight has it. Frames are read from disk one per Next(). The frame rate is the
// median of the timestamp intervals. Throws DataError as FlightReader does.
std::unique_ptr<FrameSource> OpenFlightSource(const std::string& h5);

// A video file read with OpenCV, optionally cropped to `crop` (pixels of the video's frames).
// Timestamps are index / frame rate; the rate is the container's, else `fps_if_unknown`. No
// odometry or actions. Throws DataError when the file cannot be opened or yields no frame, and
// ConfigError (naming --crop and the frame size) when the crop is not inside the frame.
std::unique_ptr<FrameSource> OpenVideoSource(const std::string& video,
                                             std::optional<cv::Rect> crop,
                                             double fps_if_unknown = 10);

// The .png/.jpg/.jpeg files of a folder in natural name order (frame2 before frame10), all of
// one size (DataError naming the file otherwise). `odometry_csv` ("" for none) gives each image
// a pose: a header row naming the columns, at least x, y, yaw, or instead vx, vy, vyaw for
// body-frame velocities (m/s, m/s, rad/s; then frame.velocity is set) (optional z, timestamp or time,
// frame; others are ignored), then one row per image. A `frame` column must count up by one
// from its first value; timestamps must increase strictly and then set the frame rate (the
// median interval), else timestamps are index / fps. A problem with the CSV is a DataError
// naming the file, the line and the column.
std::unique_ptr<FrameSource> OpenImageFolderSource(const std::string& dir,
                                                   const std::string& odometry_csv,
                                                   double fps = 10);

// A live camera (OpenCV VideoCapture device index), optionally cropped. Timestamps are seconds
// since the source was opened. Throws DataError naming the device when it cannot be opened or
// gives no frame, ConfigError when the crop is not inside its frames.
std::unique_ptr<FrameSource> OpenCameraSource(int device, std::optional<cv::Rect> crop);

// "x,y,w,h" (integer pixels, x, y >= 0, w, h > 0) as a rectangle; ConfigError naming --crop
// otherwise.
cv::Rect ParseCrop(const std::string& text);

}  // namespace lslam
