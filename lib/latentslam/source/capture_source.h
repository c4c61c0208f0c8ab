#pragma once

#include <memory>
#include <optional>
#include <string>

#include "latentslam/slam/frame_source.h"

namespace lslam {

// A video file read with OpenCV, optionally cropped to `crop` (pixels of the video's frames).
// Timestamps are index / frame rate; the rate is the container's, else `fps_if_unknown`. No
// odometry or actions. Throws DataError when the file cannot be opened or yields no frame, and
// ConfigError (naming --crop and the frame size) when the crop is not inside the frame.
std::unique_ptr<FrameSource> OpenVideoSource(const std::string& video, std::optional<cv::Rect> crop,
                                             double fps_if_unknown = 10);

// A live camera (OpenCV VideoCapture device index), optionally cropped. Timestamps are seconds
// since the source was opened. Throws DataError naming the device when it cannot be opened or
// gives no frame, ConfigError when the crop is not inside its frames.
std::unique_ptr<FrameSource> OpenCameraSource(int device, std::optional<cv::Rect> crop);

// "x,y,w,h" (integer pixels, x, y >= 0, w, h > 0) as a rectangle; ConfigError naming --crop
// otherwise.
cv::Rect ParseCrop(const std::string& text);

}  // namespace lslam
