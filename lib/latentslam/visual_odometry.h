// RatSLAM-style visual odometry for sources without odometry (after OpenRatSLAM's
// visual_odometry): each frame becomes two horizontal intensity profiles (grayscale column
// means in [0, 1] of a rotation and a translation region), each compared with the previous
// frame's under horizontal shifts by mean absolute difference. The rotation profile's best shift
// is the turn; the translation profile's smallest difference, scaled and capped, the forward
// step. Crude, but enough to map a plain video.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "latentslam/motion.h"
#include "latentslam/run_config.h"

namespace lslam {

class VisualOdometry {
 public:
  // Throws ConfigError (naming the visual_odometry key) when a region is empty (x_min >= x_max
  // or y_min >= y_max).
  explicit VisualOdometry(const VisualOdometryOptions& options);

  // One frame (CV_8UC3, RGB). Its motion since the previous frame: forward_m >= 0, left_m = 0,
  // yaw_rad > 0 when the scene moved right in the image (the camera turned left, counter-
  // clockwise). The first frame, and a frame whose size differs from the previous one, give no
  // motion. Throws std::invalid_argument for an empty or non-CV_8UC3 image.
  Motion Step(const cv::Mat& rgb);

  // The last best shifts (pixels, + = scene moved right) and differences, for diagnostics.
  int rotation_shift() const { return rotation_.shift; }
  double translation_difference() const { return translation_.difference; }

 private:
  struct Profile {
    ImageRegion region;
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;   // pixels, [x0, x1) x [y0, y1)
    int max_shift = 0;                    // pixels, at most half the region's width
    std::vector<float> current, previous;
    int shift = 0;                        // last comparison's best shift
    double difference = 0;                // and its mean absolute difference
  };
  void Setup(Profile& p) const;
  void Measure(Profile& p) const;
  static void Compare(Profile& p);

  VisualOdometryOptions options_;
  int width_ = 0, height_ = 0;
  bool has_previous_ = false;
  cv::Mat gray_;
  Profile rotation_, translation_;
};

}  // namespace lslam
