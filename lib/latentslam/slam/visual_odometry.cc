#include "latentslam/slam/visual_odometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "latentslam/util/errors.h"

namespace lslam {

namespace {

void CheckRegion(const ImageRegion& r, const std::string& key) {
  if (!(r.x_min < r.x_max) || !(r.y_min < r.y_max)) {
    throw ConfigError("visual_odometry." + key + ": empty region (x_min must be below x_max, y_min below y_max)");
  }
}

int Pixel(double fraction, int size) { return std::clamp(static_cast<int>(std::lround(fraction * size)), 0, size); }

}  // namespace

VisualOdometry::VisualOdometry(const VisualOdometryOptions& options) : options_(options) {
  CheckRegion(options.rotation_region, "rotation_region");
  CheckRegion(options.translation_region, "translation_region");
  if (options.max_shift_px < 0 || options.field_of_view_deg <= 0 || options.translation_scale_m < 0 ||
      options.max_translation_m < 0) {
    throw ConfigError(
        "visual_odometry: max_shift_px, translation_scale_m and max_translation_m "
        "must not be negative, field_of_view_deg must be positive");
  }
  rotation_.region = options.rotation_region;
  translation_.region = options.translation_region;
}

void VisualOdometry::Setup(Profile& p) const {
  // At least one pixel each way, however small the image.
  p.x0 = std::min(Pixel(p.region.x_min, width_), width_ - 1);
  p.x1 = std::max(Pixel(p.region.x_max, width_), p.x0 + 1);
  p.y0 = std::min(Pixel(p.region.y_min, height_), height_ - 1);
  p.y1 = std::max(Pixel(p.region.y_max, height_), p.y0 + 1);
  const int w = p.x1 - p.x0;
  p.max_shift = std::min(options_.max_shift_px, w / 2);
  p.current.assign(static_cast<size_t>(w), 0.0f);
  p.previous.assign(static_cast<size_t>(w), 0.0f);
  p.shift = 0;
  p.difference = 0;
}

void VisualOdometry::Measure(Profile& p) const {
  std::fill(p.current.begin(), p.current.end(), 0.0f);
  const int w = p.x1 - p.x0;
  for (int y = p.y0; y < p.y1; ++y) {
    const std::uint8_t* row = gray_.ptr<std::uint8_t>(y) + p.x0;
    for (int x = 0; x < w; ++x) p.current[static_cast<size_t>(x)] += row[x];
  }
  const float scale = 1.0f / (255.0f * static_cast<float>(p.y1 - p.y0));
  for (float& v : p.current) v *= scale;
}

void VisualOdometry::Compare(Profile& p) {
  // Shift s > 0: the scene moved s pixels right, so current[k + s] matches previous[k]. Shifts
  // are tried outwards from 0 and only a strictly smaller difference wins, so ties go to the
  // smallest shift.
  const int w = static_cast<int>(p.current.size());
  const float* cur = p.current.data();
  const float* prev = p.previous.data();
  double best = std::numeric_limits<double>::infinity();
  int best_shift = 0;
  for (int a = 0; a <= p.max_shift; ++a) {
    for (int s : {a, -a}) {
      if (a == 0 && s < 0) continue;
      const float* c = s > 0 ? cur + s : cur;
      const float* q = s > 0 ? prev : prev - s;
      const int n = w - a;
      float sum = 0;
      for (int k = 0; k < n; ++k) sum += std::fabs(c[k] - q[k]);
      const double mean = static_cast<double>(sum) / n;
      if (mean < best) {
        best = mean;
        best_shift = s;
      }
    }
  }
  p.shift = best_shift;
  p.difference = best;
}

Motion VisualOdometry::Step(const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    throw std::invalid_argument("visual odometry: expected a non-empty CV_8UC3 RGB image");
  }
  if (rgb.cols != width_ || rgb.rows != height_) {
    width_ = rgb.cols;
    height_ = rgb.rows;
    Setup(rotation_);
    Setup(translation_);
    has_previous_ = false;
  }
  cv::cvtColor(rgb, gray_, cv::COLOR_RGB2GRAY);
  Measure(rotation_);
  Measure(translation_);
  Motion m;
  if (has_previous_) {
    Compare(rotation_);
    Compare(translation_);
    const double rad_per_px = options_.field_of_view_deg * kPi / 180.0 / width_;
    m.yaw_rad = rotation_.shift * rad_per_px;
    m.forward_m = std::min(options_.translation_scale_m * translation_.difference, options_.max_translation_m);
  } else {
    rotation_.shift = 0;
    translation_.shift = 0;
    rotation_.difference = translation_.difference = 0;
  }
  rotation_.current.swap(rotation_.previous);
  translation_.current.swap(translation_.previous);
  has_previous_ = true;
  return m;
}

}  // namespace lslam
