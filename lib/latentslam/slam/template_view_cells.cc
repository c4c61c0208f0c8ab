#include "latentslam/slam/template_view_cells.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "latentslam/util/errors.h"

namespace lslam {

void CheckTemplateBudget(const TemplateViewCellOptions& o, double cells, const std::string& origin) {
  const double values = cells * o.width * o.height;
  if (values <= kMaxTemplateValues) return;
  std::ostringstream m;
  m << std::fixed << std::setprecision(0) << origin
    << ": view_cells.template_width, view_cells.template_height: " << o.width << " x " << o.height
    << " values a template, up to " << cells << " templates (one a frame): " << values
    << " values, more than the template cells' budget of " << kMaxTemplateValues
    << " (smaller templates, or fewer frames with --max-frames)";
  throw ConfigError(m.str());
}

TemplateViewCells::TemplateViewCells(const TemplateViewCellOptions& options)
    : options_(options), w_(options.width), h_(options.height) {
  if (w_ < 1 || h_ < 1 || options.step_match < 1 || options.shift_match < 0 || 2 * options.shift_match >= w_) {
    throw std::invalid_argument(
        "template view cells: template_width must exceed 2 * shift_match (and sizes and "
        "step_match must be positive)");
  }
  cells_ = static_cast<size_t>(w_) * h_;
  profile_.resize(cells_);
}

void TemplateViewCells::MakeProfile(const std::uint8_t* rgb, int width, int height) {
  if (rgb == nullptr || width < 1 || height < 1) {
    throw std::invalid_argument("template view cells: empty image");
  }
  const size_t pixels = static_cast<size_t>(width) * height;
  if (gray_.size() != pixels) {
    gray_.resize(pixels);
    gray_f_.resize(pixels);
  }
  // Views on our own buffers: OpenCV writes into them without allocating.
  const cv::Mat src(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb));
  cv::Mat gray(height, width, CV_8UC1, gray_.data());
  cv::Mat gray_f(height, width, CV_32FC1, gray_f_.data());
  cv::Mat small(h_, w_, CV_32FC1, profile_.data());
  cv::cvtColor(src, gray, cv::COLOR_RGB2GRAY);
  gray.convertTo(gray_f, CV_32F, 1.0 / 255.0);
  cv::resize(gray_f, small, small.size(), 0, 0, cv::INTER_AREA);  // block averages
  if (options_.normalisation > 0) {
    double mean = 0;
    for (float v : profile_) mean += v;
    mean /= static_cast<double>(cells_);
    if (mean > 0) {
      const double scale = options_.normalisation / mean;
      for (float& v : profile_) v = static_cast<float>(std::clamp(v * scale, 0.0, 1.0));
    }
  }
}

double TemplateViewCells::Compare(const float* t, double bound) const {
  // OpenRatSLAM's shifted match: the frame's middle columns [s, w - s) against the template's
  // columns [o, o + w - 2s) for o = 0, step, ..., 2s.
  const int s = options_.shift_match;
  const int span = w_ - 2 * s;
  const double compared = static_cast<double>(span) * h_;
  double best = bound * compared;
  for (int o = 0; o <= 2 * s; o += options_.step_match) {
    double sum = 0;
    for (int r = 0; r < h_ && sum <= best; ++r) {
      const float* a = profile_.data() + static_cast<size_t>(r) * w_ + s;
      const float* b = t + static_cast<size_t>(r) * w_ + o;
      float row = 0;
      for (int c = 0; c < span; ++c) row += std::fabs(a[c] - b[c]);
      sum += row;
    }
    best = std::min(best, sum);
  }
  return best / compared;
}

ViewCellMatch TemplateViewCells::Observe(const std::uint8_t* rgb, int width, int height) {
  MakeProfile(rgb, width, height);
  ViewCellMatch m;
  for (int id = 0; id < count_; ++id) {
    const double d = Compare(cell(id), m.best_distance);
    if (d < m.best_distance) {
      m.best_distance = d;
      m.best_cell = id;
    }
  }
  if (m.best_cell >= 0 && m.best_distance <= options_.threshold) {
    m.cell = m.best_cell;
    return m;
  }
  templates_.insert(templates_.end(), profile_.begin(), profile_.end());
  m.cell = count_++;
  m.created = true;
  return m;
}

}  // namespace lslam
