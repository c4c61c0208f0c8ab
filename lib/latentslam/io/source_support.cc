#include "latentslam/io/source_support.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "latentslam/util/errors.h"

namespace lslam {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string RectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}

std::string NumberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// 1 / the median interval between timestamps, or `fallback` when there is none.
double MedianRate(const std::vector<double>& t, double fallback) {
  if (t.size() < 2) return fallback;
  std::vector<double> dt(t.size() - 1);
  for (size_t i = 0; i + 1 < t.size(); ++i) dt[i] = t[i + 1] - t[i];
  const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  return std::isfinite(*mid) && *mid > 0 ? 1.0 / *mid : fallback;
}

void CheckRate(double hz, const char* what) {
  if (!std::isfinite(hz) || hz <= 0) {
    throw std::invalid_argument(std::string(what) + " must be positive, got " + NumberText(hz));
  }
}

// Makes `m` a continuous rows x cols CV_8UC3 matrix, keeping its buffer when it already is one.
void Prepare(cv::Mat& m, int rows, int cols) {
  if (!m.isContinuous()) m.release();
  m.create(rows, cols, CV_8UC3);
}

// A decoded OpenCV image (BGR, or gray / BGRA) into `rgb`, reusing rgb's buffer.
void ToRgb(const cv::Mat& src, cv::Mat& rgb) {
  Prepare(rgb, src.rows, src.cols);
  switch (src.channels()) {
    case 1: cv::cvtColor(src, rgb, cv::COLOR_GRAY2RGB); break;
    case 4: cv::cvtColor(src, rgb, cv::COLOR_BGRA2RGB); break;
    default: cv::cvtColor(src, rgb, cv::COLOR_BGR2RGB); break;
  }
}

void ClearExtras(Frame& f) {
  f.odometry.reset();
  f.velocity.reset();
  f.action.clear();
  f.groundtruth.reset();
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  std::string t = s.substr(b, e - b);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}


}  // namespace lslam
