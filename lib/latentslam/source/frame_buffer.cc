#include "latentslam/source/frame_buffer.h"

#include <opencv2/imgproc.hpp>

namespace lslam {

void PrepareRgb(cv::Mat& m, int rows, int cols) {
  if (!m.isContinuous()) m.release();
  m.create(rows, cols, CV_8UC3);
}

void ToRgb(const cv::Mat& src, cv::Mat& rgb) {
  PrepareRgb(rgb, src.rows, src.cols);
  switch (src.channels()) {
    case 1:
      cv::cvtColor(src, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 4:
      cv::cvtColor(src, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      cv::cvtColor(src, rgb, cv::COLOR_BGR2RGB);
      break;
  }
}

void ClearExtras(Frame& f) {
  f.odometry.reset();
  f.velocity.reset();
  f.action.clear();
  f.groundtruth.reset();
}

}  // namespace lslam
