// RatSLAM-style visual odometry for sources without odometry (after OpenRatSLAM's
// visual_odometry): each frame becomes two horizontal intensity profiles (grayscale column
// means in [0, 1] of a rotation and a translation region), each compared with the previous
// frame's under horizontal shifts by mean absolute difference. The rotation profile's best shift
// is the turn; the translation profile's smallest difference, scaled and capped, the forward
// step. Crude, but enough to map a plain video.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "latentslam/slam/motion.h"
#include "latentslam/util/config.h"

namespace lslam {

// A rectangle of the image, as fractions of its width and height (x from the left, y from the
// top).
struct ImageRegion {
  double x_min = 0.0;
  double x_max = 1.0;
  double y_min = 0.0;
  double y_max = 1.0;
};

// RatSLAM's visual odometry, for sources without odometry (OpenRatSLAM visual_odometry): the
// column-mean intensity profiles of two regions, each compared with the previous frame's under
// horizontal shifts of up to max_shift_px. The rotation region's best shift gives the turn
// (shift * field_of_view_deg / image width), the translation region's best mean absolute
// difference the forward step (translation_scale_m * difference, at most max_translation_m).
// Per frame, not per second. Defaults: the whole image for both, the synthetic lab camera's
// 70 degree field of view, OpenRatSLAM's 40-pixel search, and a scale fitted to synthetic lab
// flights (0.08 m per frame at a typical difference of 0.01), capped at 2 m/s at 10 fps.
struct VisualOdometryOptions {
  ImageRegion rotation_region;
  ImageRegion translation_region;
  double field_of_view_deg = 70.0;
  int max_shift_px = 40;
  double translation_scale_m = 8.0;
  double max_translation_m = 0.2;
};

template <class V>
void VisitFields(V& v, ImageRegion& o) {
  v("x_min", o.x_min, config::Between(0, 1));
  v("x_max", o.x_max, config::Between(0, 1));
  v("y_min", o.y_min, config::Between(0, 1));
  v("y_max", o.y_max, config::Between(0, 1));
}

template <class V>
void VisitFields(V& v, VisualOdometryOptions& o) {
  v("rotation_region", o.rotation_region);
  v("translation_region", o.translation_region);
  v("field_of_view_deg", o.field_of_view_deg, config::Between(1, 360));
  v("max_shift_px", o.max_shift_px, config::Between(0, 4096));
  v("translation_scale_m", o.translation_scale_m, config::Between(0, 100));
  v("max_translation_m", o.max_translation_m, config::Between(0, 100));
}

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
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // pixels, [x0, x1) x [y0, y1)
    int max_shift = 0;                   // pixels, at most half the region's width
    std::vector<float> current, previous;
    int shift = 0;          // last comparison's best shift
    double difference = 0;  // and its mean absolute difference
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
